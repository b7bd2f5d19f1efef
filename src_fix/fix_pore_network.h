/* -*- c++ -*- ----------------------------------------------------------
   fracnet: fix pore/network -- pore-network fluid flow coupled to 2D
   bonded disks (paper Sections 2.2-2.4).  See docs/fix_pore_network.md
   (command reference) and docs/physics-fluid.md (equations, decisions).

   Parallel layout: a pore lives in a slot of its anchor atom (lowest ID
   of its ring), a channel in a slot of the lower-ID atom of its pair.
   Slots are fixed-width per-atom arrays that migrate with their atoms
   and go into the per-atom restart data, so no rank holds a global
   array of pores or channels.
------------------------------------------------------------------------- */

#ifndef LMP_FIX_PORE_NETWORK_H
#define LMP_FIX_PORE_NETWORK_H

#include "fix.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixPoreNetwork : public Fix {
 public:
  // channel states: broken = bonded when the fix started, bond gone or flagged open since
  // (permanent); unbonded = no bond when the fix started (pre-existing flaw, open contact)
  enum { UNDETERMINED = -1, INTACT = 0, BROKEN = 1, UNBONDED = 2 };
  // fields of one pore slot (doubles)
  enum {
    P_ID,         // pore ID (0 = empty slot)
    P_PRESS,      // pressure (Pa)
    P_VD,         // pore area Vd of Eq. 13 at the last fluid update (m^2)
    P_VDPREV,     // Vd of the previous update (mechanical term of `volume_change yes`)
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
    C_ID,        // channel ID (0 = empty slot)
    C_TAGI,      // atom_i, atom_j of the file: pore_left is on the left of i -> j
    C_TAGJ,
    C_PL,        // pore_left ID (0 = outside), its anchor atom ID and slot there
    C_ANCL,
    C_SLOTL,
    C_PR,        // pore_right ID, anchor, slot
    C_ANCR,
    C_SLOTR,
    C_STATE,     // INTACT, BROKEN, UNBONDED (UNDETERMINED before the first setup)
    C_APER,      // aperture (m)
    C_FLOW,      // mean flow rate left -> right over the last fluid update (m^2/s)
    C_LEN,       // length L = distance between the centres (m)
    C_FORCE,     // normal force F of an intact bond (N/m, > 0 compressive), else 0
    C_COND,      // conductance a^3 / (12 mu L), 0 for a sealed channel to the outside
    C_XM,        // contact midpoint
    C_YM,
    NCF
  };
  static constexpr int NPORE_COLS = 7;
  static constexpr int NCHANNEL_COLS = 12;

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

 private:
  enum { EXPLICIT, LIMITED };
  enum { BOND_FORCE_AUTO, BOND_FORCE_SINGLE };
  enum { COMM_FULL, COMM_VD, COMM_PRESS, COMM_ACC3, COMM_ACC1, COMM_FORCE };
  struct FluidSet {
    std::string name;
    double value;
    long count;    // pores in the file's set (-1 = not found)
  };
  struct PoreRecord;
  struct ChannelRecord;

  // Hot-loop plans, rebuilt at every reneighbouring from the per-atom slots (the home of the
  // state: they migrate and go to restart files).  Compact arrays, because a fluid update is
  // limited by memory traffic.  Offsets index the contiguous blocks behind pslot (rows of
  // wp * NPF doubles), pacc (3 * wp) and dvacc (wp), so they survive memory->grow and change
  // only when atoms are reordered.
  struct ChannelPlan {
    int i, j;     // owner (local, lower ID) and partner (closest image)
    int s;        // the channel's slot in cslot[i]
    int bond;     // slot of the bond to j in atom i's list (cache, -1 if not found yet)
    int al, ar;   // left / right pore slot index (anchor * wp + slot), -1 = outside
    int flow;     // index in flow_plan (conducting channels), -1 for a sealed one
    int flip;     // 1 if the file's atom_i is j (pore_left is on the left of atom_i -> atom_j)
    int state;    // INTACT, BROKEN, UNBONDED (C_STATE, written there when it changes)
  };
  struct FlowPlan {    // a conducting channel in the substeps: both sides are pores
    int pl, pr;        // pslot offsets of the two pore slots
    int al, ar;        // their dvacc offsets
    double cond;       // a^3 / (12 mu L) (Eq. 5)
    double vol;        // volume moved left -> right during this update
  };
  struct ShearPlan {    // the viscous shear of a conducting channel (Eq. 14-15)
    double aper, tx, ty;    // aperture, unit vector from the left to the right pore
    int i, j;               // the two particles
  };
  struct PorePlan {
    int i, s;      // anchor and slot
    int ring, n;   // first visit in ring_local and arc_dir, walk length
  };
  enum { O_APER, O_LEN, O_FORCE, O_XM, O_YM, NOUT };    // per-channel outputs of an update

  // parameters
  std::string network_file;
  double mu, kf, a0, f0, ac0, lambda, mexp, p0;
  int fluid_every;
  double dt_fixed, safety;
  int scheme;
  double alpha;
  int volume_change, forces_flag;
  double vd_floor;
  long max_substeps;
  int bond_force;    // BOND_FORCE_AUTO: the bond style's published normal forces if it has them
  std::vector<FluidSet> inject_sets, pressure_sets, p0_sets;

  // network size and per-atom slot widths (global maxima, found at load)
  long npores_total, nchannels_total;
  int wp, wr, wc;
  double ring_extent;    // largest distance between two atoms of one ring at load

  // per-atom state (migrates; restart) and scratch (local + ghost, not migrated)
  double **pslot;      // wp * NPF per atom; ghost rows hold forward-communicated copies
  double **ringtag;    // wr ring atom IDs per atom (pores anchored there)
  double **cslot;      // wc * NCF per atom
  double **ffluid;     // per-atom fluid force (fx, fy) of the last update
  double **pacc;       // 3 accumulators per pore slot: cracks, sum C, sum C intact (reverse comm)
  double **dvacc;      // volume increment per pore slot of one substep (reverse comm)
  int nmax_alloc;
  std::vector<ChannelPlan> chan_plan;    // owned channels, in atom order
  std::vector<FlowPlan> flow_plan;       // the conducting ones among them
  std::vector<ShearPlan> shear_plan;
  std::vector<double> chan_out;          // NOUT values per channel of the last geometry()
  std::vector<PorePlan> pore_plan;       // owned pores, in atom order
  std::vector<int> ring_local;           // local index of every ring visit (closest image)
  std::vector<double> arc_dir;           // per visit: arc-force direction per unit P R
  std::vector<int> force_atoms;          // local atoms of the group with a fluid force
  // the pore-side angles are computed in chunks of about ANGLE_CHUNK visits (cache-resident)
  static constexpr int ANGLE_CHUNK = 512;
  std::vector<double> visit_cross, visit_dot, visit_theta, chunk_area;
  // Channel outputs reach cslot lazily: an atom's channel rows are written (sync_outputs) when
  // it is packed for exchange or restart, copied, or when output or the end of a run needs
  // them; out_epoch[i] == epoch means they are current.  first_chan[i], nchan[i]: its plan rows.
  int *out_epoch, *first_chan, *nchan_at;
  int epoch;
  double flow_elapsed;    // fluid time of the last update (mean flow = vol / flow_elapsed)
  int comm_mode;
  int ghosts_stale;    // ghost pore slots not yet filled since the last reneighbouring

  // bond contract (init)
  int *open_types;
  int single_returns_force;
  int force_source_reported;    // -1 not yet, 0 Bond::single(), 1 published normal forces
  int cutoff_checked;
  int callbacks;    // 1 once registered with Atom (grow, restart)

  // global state (restart) and statistics
  int initialized;
  bigint last_update_step;
  double fluid_time, vol_injected, vol_stored, vol_outflow;
  double dt_used, dt_c, dt_cm;
  long nsub_last;
  std::vector<double> pset_inflow;
  double p_max, p_mean;
  long n_broken, n_unbonded;
  std::vector<double> vdsum, vdsum_all;    // per injection set: sum of Vd (scratch)
  std::vector<double> stat_buf, stat_all;  // reduction buffers of statistics()
  double loc_injected, loc_stored, loc_outflow;
  int stats_stale, dt_reduced;
  double dt_local[2];
  std::vector<double> loc_pset;

  void parse_args(int, char **);
  void read_network();
  void allocate_slots(const std::vector<PoreRecord> &, const std::vector<ChannelRecord> &);
  [[noreturn]] void arg_error(const std::string &);
  void raise_first_error(long, const std::string &);

  void build_lists();
  void geometry();
  void fluid_update();
  void substep(double, double, int);
  void fluid_forces(bool arcs_done = false);
  void add_arc_forces(const PorePlan &);
  void sync_outputs(int);
  void list_force_atoms();
  void sync_all_outputs();
  void statistics();
  bool intact_bond(ChannelPlan &, int &) const;
  template <int NCOL> void zero_accumulators(double **);
};

}    // namespace LAMMPS_NS

#endif
