/* -*- c++ -*- ----------------------------------------------------------
   fracnet: counters of the communication fix pore/network adds to a
   LAMMPS run (keyword comm_stats, docs/fix_pore_network.md "Parallel
   notes"; the model built on them: bench/README.md "Communication").

   What goes over the wire is read off the pack/unpack calls that
   CommBrick::forward_comm(Fix *) and reverse_comm(Fix *) make: one pack
   and one unpack per swap, in that order; a swap with another rank
   unpacks from its receive buffer, a swap with itself from the buffer it
   packed.  So a swap whose unpack buffer differs from its pack buffer is
   a message to another rank (sent when it packed atoms, received when it
   unpacks atoms), and the values it packed are what that message carries.
   Collectives (MPI_Allreduce) and the per-atom values the fix adds to
   the messages of atom migration (pack_exchange) are counted by the
   caller.  Plain C++ (no LAMMPS, no MPI): tests/cpp/test_comm_stats.cpp.
------------------------------------------------------------------------- */

#ifndef FRACNET_COMM_STATS_H
#define FRACNET_COMM_STATS_H

namespace LAMMPS_NS {
namespace CommStats {

// where the fix communicates
enum Site {
  GEOMETRY,     // fluid update: crack counts and conductance sums of ghost pores (reverse), max/sum
  SOLVE,        // fluid update: ghost pressures and areas, CG products, fluxes; the reductions
  FORCES,       // fluid update: pressures for the forces (forward), fluid forces (reverse)
  PREDICTOR,    // steps between updates: the predictor's forces (reverse)
  REBUILD,      // reneighbouring: the lost-atom check, reference positions of the ghosts
  MIGRATE,      // reneighbouring: the fix's slots in the messages of migrating atoms
  OUTPUT,       // statistics reduced for thermo output and restart files
  NSITE
};
constexpr const char *SITE_NAMES[NSITE] = {"geometry", "solve",   "forces", "predictor",
                                           "rebuild",  "migrate", "output"};

// one site's counts on one rank (values are 8-byte doubles)
struct Tally {
  long forward = 0, reverse = 0;    // forward / reverse communications started
  long swaps = 0;                   // swaps of those (pack calls)
  long remote = 0;                  // swaps with another rank
  long messages = 0;                // messages sent (remote swaps that packed atoms)
  long values = 0;                  // values sent in them
  long fwd_atoms = 0;               // atoms packed into them: forward (the send lists)
  long rev_atoms = 0;               // reverse (the ghosts received from other ranks)
  long recv_messages = 0;           // messages received (remote swaps that unpacked atoms)
  long recv_values = 0;
  long collectives = 0;       // collective calls (allreduce)
  long coll_bytes = 0;        // bytes each rank contributes to them
  long migrated = 0;          // atoms that left this rank (MIGRATE)
  long migrate_values = 0;    // values the fix added to their messages
};
constexpr int NFIELD = 14;    // longs of a Tally (MPI reductions move it as an array)

class Counter {
 public:
  bool on = false;    // counting at all (the checks of the callers are on this flag)
  int site = SOLVE;
  Tally tally[NSITE];

  void reset()
  {
    for (auto &t : tally) t = Tally();
  }
  // a communication of `per_atom` values per atom starts (forward or reverse)
  void begin(bool forward, int per_atom)
  {
    Tally &t = tally[site];
    if (forward)
      t.forward++;
    else
      t.reverse++;
    width = per_atom;
    forward_comm = forward;
  }
  // a pack call: `natoms` atoms, `nvalues` values into buf
  void packed(const double *buf, int natoms, int nvalues)
  {
    tally[site].swaps++;
    pack_buf = buf;
    pack_atoms = natoms;
    pack_values = nvalues;
  }
  // the unpack call of the same swap: `natoms` atoms from buf
  void unpacked(const double *buf, int natoms)
  {
    if (buf == pack_buf) return;    // a swap with itself: a copy, no message
    Tally &t = tally[site];
    t.remote++;
    if (pack_atoms > 0) {
      t.messages++;
      t.values += pack_values;
      (forward_comm ? t.fwd_atoms : t.rev_atoms) += pack_atoms;
    }
    if (natoms > 0) {
      t.recv_messages++;
      t.recv_values += (long) natoms * width;
    }
    pack_buf = nullptr;
  }
  void collective(long bytes)
  {
    tally[site].collectives++;
    tally[site].coll_bytes += bytes;
  }
  void migrate(int nvalues)
  {
    tally[MIGRATE].migrated++;
    tally[MIGRATE].migrate_values += nvalues;
  }
  // the tallies as NSITE * NFIELD longs (for a gather), and back
  void flatten(long *out) const
  {
    for (int s = 0; s < NSITE; s++) {
      const Tally &t = tally[s];
      const long f[NFIELD] = {t.forward,       t.reverse,       t.swaps,       t.remote,
                              t.messages,      t.values,        t.fwd_atoms,   t.rev_atoms,
                              t.recv_messages, t.recv_values,   t.collectives, t.coll_bytes,
                              t.migrated,      t.migrate_values};
      for (int k = 0; k < NFIELD; k++) out[s * NFIELD + k] = f[k];
    }
  }
  static Tally unflatten(const long *in)
  {
    Tally t;
    long *f[NFIELD] = {&t.forward,       &t.reverse,       &t.swaps,       &t.remote,
                       &t.messages,      &t.values,        &t.fwd_atoms,   &t.rev_atoms,
                       &t.recv_messages, &t.recv_values,   &t.collectives, &t.coll_bytes,
                       &t.migrated,      &t.migrate_values};
    for (int k = 0; k < NFIELD; k++) *f[k] = in[k];
    return t;
  }

 private:
  int width = 0;
  bool forward_comm = true;
  const double *pack_buf = nullptr;
  int pack_atoms = 0, pack_values = 0;
};

}    // namespace CommStats
}    // namespace LAMMPS_NS

#endif
