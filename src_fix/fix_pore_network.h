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
  void pack_local_channels(double **) const;

 private:
  enum { EXPLICIT, LIMITED };
  enum { COMM_FULL, COMM_PRESS, COMM_ACC3, COMM_ACC1, COMM_FORCE };
  struct FluidSet {
    std::string name;
    double value;
    long count;    // pores in the file's set (-1 = not found)
  };
  struct PoreRecord;
  struct ChannelRecord;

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
  double **pacc;       // 3 accumulators per pore slot (reverse communicated)
  int **ring_idx;      // local index of each ring atom (closest image to the anchor)
  int **chan_idx;      // per channel slot: partner, left anchor, right anchor (local)
  int nmax_alloc;
  std::vector<int> pore_i, pore_s, chan_i, chan_s;    // owned slots, built at reneighboring
  int comm_mode;

  // bond contract (init)
  int *open_types;
  int single_returns_force;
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
  void fluid_forces();
  void statistics();
  void zero_pacc(int);
  bool intact_bond(int, int, int &) const;
};

}    // namespace LAMMPS_NS

#endif
