/* ----------------------------------------------------------------------
   fracnet: per-bond history storage of bond style gbm/2d (see header).
------------------------------------------------------------------------- */

#include "fix_bond_state_gbm2d.h"

#include "atom.h"
#include "error.h"
#include "memory.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;
using namespace GBMState;

/* ---------------------------------------------------------------------- */

FixBondStateGBM2D::FixBondStateGBM2D(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), nmax(0), state_(nullptr), record_(nullptr), fnormal_(nullptr)
{
  if (narg != 3) error->all(FLERR, "Fix {} is internal to bond style gbm/2d: no arguments", style);
  if (!atom->molecular || atom->bond_per_atom <= 0)
    error->all(FLERR, "Fix {} needs a molecular atom style with bonds", style);

  nslot = atom->bond_per_atom;
  restart_peratom = 1;
  create_attribute = 1;
  maxexchange = nslot * (NSTATE + NBREAK);

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
}

/* ---------------------------------------------------------------------- */

FixBondStateGBM2D::~FixBondStateGBM2D()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(state_);
  memory->destroy(record_);
  memory->destroy(fnormal_);
}

/* ---------------------------------------------------------------------- */

int FixBondStateGBM2D::setmask()
{
  return 0;
}

/* ---------------------------------------------------------------------- */

void FixBondStateGBM2D::init()
{
  if (atom->bond_per_atom != nslot)
    error->all(FLERR,
               "Fix {}: bonds per atom changed from {} to {} since the bond history was created",
               style, nslot, atom->bond_per_atom);
}

/* ---------------------------------------------------------------------- */

void FixBondStateGBM2D::zero(int i)
{
  memset(state_[i], 0, sizeof(double) * nslot * NSTATE);
  memset(record_[i], 0, sizeof(double) * nslot * NBREAK);
  memset(fnormal_[i], 0, sizeof(double) * nslot);
}

void FixBondStateGBM2D::grow_arrays(int nmax_new)
{
  memory->grow(state_, nmax_new, nslot * NSTATE, "bond/state/gbm2d:state");
  memory->grow(record_, nmax_new, nslot * NBREAK, "bond/state/gbm2d:record");
  memory->grow(fnormal_, nmax_new, nslot, "bond/state/gbm2d:fnormal");
  for (int i = nmax; i < nmax_new; i++) zero(i);
  nmax = nmax_new;
}

void FixBondStateGBM2D::copy_arrays(int i, int j, int /*delflag*/)
{
  memcpy(state_[j], state_[i], sizeof(double) * nslot * NSTATE);
  memcpy(record_[j], record_[i], sizeof(double) * nslot * NBREAK);
  memcpy(fnormal_[j], fnormal_[i], sizeof(double) * nslot);
}

void FixBondStateGBM2D::set_arrays(int i)
{
  zero(i);
}

/* ---------------------------------------------------------------------- */

int FixBondStateGBM2D::pack_exchange(int i, double *buf)
{
  const int ns = nslot * NSTATE, nb = nslot * NBREAK;
  memcpy(buf, state_[i], sizeof(double) * ns);
  memcpy(buf + ns, record_[i], sizeof(double) * nb);
  return ns + nb;
}

int FixBondStateGBM2D::unpack_exchange(int nlocal, double *buf)
{
  const int ns = nslot * NSTATE, nb = nslot * NBREAK;
  memcpy(state_[nlocal], buf, sizeof(double) * ns);
  memcpy(record_[nlocal], buf + ns, sizeof(double) * nb);
  return ns + nb;
}

/* ----------------------------------------------------------------------
   restart: first value is the count of values including itself
------------------------------------------------------------------------- */

int FixBondStateGBM2D::pack_restart(int i, double *buf)
{
  const int n = 1 + pack_exchange(i, buf + 1);
  buf[0] = n;
  return n;
}

void FixBondStateGBM2D::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  const int n = static_cast<int>(extra[nlocal][m]);
  if (n != 1 + nslot * (NSTATE + NBREAK))
    error->one(FLERR, "Fix {}: restart data has {} values per atom, expected {}", style, n,
               1 + nslot * (NSTATE + NBREAK));
  unpack_exchange(nlocal, &extra[nlocal][m + 1]);
}

int FixBondStateGBM2D::size_restart(int /*nlocal*/)
{
  return 1 + nslot * (NSTATE + NBREAK);
}

int FixBondStateGBM2D::maxsize_restart()
{
  return 1 + nslot * (NSTATE + NBREAK);
}

double FixBondStateGBM2D::memory_usage()
{
  return (double) nmax * nslot * (NSTATE + NBREAK + 1) * sizeof(double);
}
