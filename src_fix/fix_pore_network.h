/* -*- c++ -*- ----------------------------------------------------------
   fracnet: fix pore/network -- pore-network fluid flow coupled to 2D
   bonded disks (paper Sections 2.2-2.4).  See docs/fix_pore_network.md
   (command reference) and docs/physics-fluid.md (equations, decisions).

   The fix keeps the arguments, the network topology, the per-atom state,
   communication and restart; the physics is PoreFlow::Solver
   (pore_flow_solver.h), the file format PoreNetworkFormat
   (pore_network_format.h).

   Parallel layout: a pore lives in a slot of its anchor atom (lowest ID
   of its ring), a channel in a slot of the lower-ID atom of its pair.
   Slots are fixed-width per-atom arrays that migrate with their atoms
   and go into the per-atom restart data, so no rank holds a global
   array of pores or channels.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(pore/network,FixPoreNetwork);
// clang-format on
#else

#ifndef FRACNET_FIX_PORE_NETWORK_H
#define FRACNET_FIX_PORE_NETWORK_H

#include "fix.h"

#include "comm_stats.h"
#include "pore_flow_solver.h"

#include <memory>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixPoreNetwork : public Fix {
 public:
  // channel states (PoreFlow::ChannelState): broken = bonded when the fix started, bond gone
  // or flagged open since (permanent); unbonded = no bond when the fix started
  static constexpr int UNDETERMINED = PoreFlow::UNDETERMINED, INTACT = PoreFlow::INTACT,
                       BROKEN = PoreFlow::BROKEN, UNBONDED = PoreFlow::UNBONDED;
  // fields of one pore slot (doubles)
  enum {
    P_ID,         // pore ID (0 = empty slot)
    P_PRESS,      // pressure (Pa)
    P_VF,         // fluid volume at the reference pressure 0 (m^2; model mass)
    P_VD,         // pore area Vd of Eq. 13 at the last fluid update (m^2)
    P_INJ,        // index of its injection set, -1 if none
    P_FIX,        // index of its fixed-pressure set, -1 if none
    P_RINGOFF,    // offset of its ring in the anchor's ring-tag row
    P_RINGLEN,    // ring (walk) length
    P_NCRACK,     // number n of broken channels around it (Eq. 13)
    P_CX,         // pore centre = mean of the ring vertices
    P_CY,
    NPF
  };
  // fields of one channel slot (doubles)
  enum {
    C_ID,      // channel ID (0 = empty slot)
    C_TAGI,    // atom_i, atom_j of the file: pore_left is on the left of i -> j
    C_TAGJ,
    C_PL,    // pore_left ID (0 = outside), its anchor atom ID and slot there
    C_ANCL,
    C_SLOTL,
    C_PR,    // pore_right ID, anchor, slot
    C_ANCR,
    C_SLOTR,
    C_STATE,    // INTACT, BROKEN, UNBONDED (UNDETERMINED before the first setup)
    C_APER,     // aperture (m)
    C_FLOW,     // mean flow rate left -> right over the last fluid update (m^2/s)
    C_LEN,      // length L = distance between the centres (m)
    C_FORCE,    // normal force F of an intact bond (N/m, > 0 compressive), else 0
    C_COND,     // conductance a^3 / (12 mu L), 0 for a sealed channel to the outside
    C_XM,       // contact midpoint
    C_YM,
    NCF
  };
  static constexpr int NPORE_COLS = 9;
  static constexpr int NCHANNEL_COLS = 12;
  static constexpr int NGLOBAL = 20;    // global vector entries before the per-set outflows

  FixPoreNetwork(class LAMMPS *, int, char **);
  ~FixPoreNetwork() override;
  int setmask() override;
  void init() override;
  void setup_pre_neighbor() override;
  void pre_neighbor() override;
  void setup(int) override;
  void post_run() override;
  void post_force(int) override;
  double compute_vector(int) override;

  void write_restart(FILE *) override;
  void restart(char *) override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

  // rows for compute pore/local and compute channel/local (owned pores / channels)
  int count_local_pores() const;
  void pack_local_pores(double **) const;
  int count_local_channels() const;
  void pack_local_channels(double **);
  const std::string &network_path() const { return network_file; }

 private:
  enum { BOND_FORCE_AUTO, BOND_FORCE_SINGLE };
  enum { SINGLE_FORCE_AUTO, SINGLE_FORCE_FR, SINGLE_FORCE_F };
  enum { COMM_SLOTS, COMM_FORCE, COMM_PRED, COMM_XREF };
  struct FluidSet {
    std::string name;
    double value;
    long count;    // pores in the file's set (-1 = not found)
  };
  struct PoreRecord;
  struct ChannelRecord;
  class SlotExchange;
  friend class SlotExchange;

  // The channels this rank owns, in atom order (rebuilt at every reneighbouring); the
  // solver's channel c is chan_plan[c].
  struct ChannelPlan {
    int i, j;     // owner (local, lower ID) and partner (closest image)
    int s;        // the channel's slot in cslot[i]
    int bond;     // slot of the bond to j in atom i's list (cache, -1 if not found yet)
    int state;    // INTACT, BROKEN, UNBONDED (C_STATE, written there when it changes)
  };
  struct PorePlan {
    int i, s;    // anchor and slot
  };

  // parameters
  std::string network_file;
  PoreFlow::Parameters par;
  double p0;
  int fluid_every;
  double dt_fixed, safety;
  int forces_flag;
  long max_substeps;
  int bond_force;    // BOND_FORCE_AUTO: the bond style's published normal forces if it has them
  // how fforce of Bond::single() gives F: SINGLE_FORCE_FR F = fforce r, SINGLE_FORCE_F F = fforce
  int single_force;
  std::vector<FluidSet> inject_sets, pressure_sets, p0_sets;

  // network size and per-atom slot widths (global maxima, found at load)
  long npores_total, nchannels_total;
  int wp, wr, wc;
  double ring_extent;    // largest distance from a pore's anchor to its ring atoms at load

  // per-atom state (migrates; restart) and scratch (local + ghost, not migrated)
  double **pslot;      // wp * NPF per atom (owned pores only)
  double **ringtag;    // wr ring atom IDs per atom (pores anchored there)
  double **cslot;      // wc * NCF per atom
  double **ffluid;     // per-atom fluid force (fx, fy) applied in the last step, and the
                       // fluid-spring stiffness (N/m) of the saturated pores around the atom
  double **fshear;     // per-atom viscous shear force of the last update (Eq. 14-15)
  double **xref;       // positions at the last fluid update (the predictor's reference)
  double **fpred;      // scratch: pressure forces of the predictor (local + ghost)
  int nmax_alloc;

  // the solver and its per-rank view of the network
  std::unique_ptr<PoreFlow::Solver> solver;
  std::unique_ptr<SlotExchange> exchange;
  std::vector<ChannelPlan> chan_plan;
  std::vector<PorePlan> pore_plan;
  std::vector<int> own_index;    // nlocal * wp: solver index of an owned pore slot, -1 if empty
  std::vector<int> ring_scratch;
  std::vector<double> kspring;
  std::vector<int> force_atoms;    // local atoms of the group with a fluid force
  // Channel outputs reach cslot lazily: an atom's channel rows are written (sync_outputs) when
  // it is packed for exchange or restart, copied, or when output or the end of a run needs
  // them; out_epoch[i] == epoch means they are current.  first_chan[i], nchan_at[i]: its plan rows.
  int *out_epoch, *first_chan, *nchan_at;
  int epoch;
  double flow_elapsed;    // fluid time of the last update (mean flow = vol / flow_elapsed)

  // communication of solver vectors (COMM_SLOTS) or forces (COMM_FORCE)
  int comm_mode;
  double *const *comm_vecs;
  int comm_nvec;

  // comm_stats yes: what the fix adds to the run's communication (comm_stats.h), per run
  CommStats::Counter cstats;
  bigint cs_step0;    // step at the start of the counted run
  long cs_updates, cs_rebuilds, cs_cg, cs_passes;

  // bond contract (init)
  int *open_types;
  int single_returns_force;
  int force_source_reported;    // -1 not yet, 0 Bond::single(), 1 published normal forces
  int cutoff_checked;
  int callbacks;    // 1 once registered with Atom (grow, restart)
  int spring_reported;
  long ccw_error_line;    // first pore of the file whose ring is clockwise at load
  std::string ccw_error_msg;
  int use_predictor;    // model mass with every > 1: the fluid-spring predictor between updates

  // global state (restart) and statistics
  int initialized;
  bigint last_update_step;
  double last_update_time, dt_last_update;    // time and step length of the last update
  double fluid_time, vol_injected, vol_stored, vol_outflow;
  double vf_start;       // model mass: sum(Vf) of the non-fixed pores at the first setup
  long n_unconverged;    // solves that stopped at max_iterations / max_active, cumulative
  double dt_used;
  PoreFlow::UpdateStats last_stats;
  std::vector<double> pset_inflow;
  double p_max, p_mean, unfilled_total, vd_total, vf_total, spring_dt;
  long n_broken, n_unbonded, n_unsat;
  std::vector<double> stat_buf, stat_all;    // reduction buffers of statistics()
  int stats_stale;

  void parse_args(int, char **);
  void check_update(bigint);
  double stored_change() const;
  void read_network();
  void allocate_slots(const std::vector<PoreRecord> &, const std::vector<ChannelRecord> &);
  [[noreturn]] void arg_error(const std::string &);
  void raise_first_error(long, const std::string &);

  void build_lists();
  void update_channel_states();
  void geometry();
  void fluid_update();
  double current_time() const;
  void fluid_forces();
  void predictor_forces();
  bool predictor_active() const;
  void store_pore_state();
  void report_fluid_spring();
  void sync_outputs(int);
  int pack_slots(int, double *);    // the per-atom state (exchange and restart)
  void list_force_atoms();
  void sync_all_outputs();
  void statistics();
  void report_comm_stats();
  bool intact_bond(ChannelPlan &, int &) const;
  int slot_index(int i, int s) const;
  int pack_comm_vectors(int i, double *buf, int m) const;
};

}    // namespace LAMMPS_NS

#endif
#endif
