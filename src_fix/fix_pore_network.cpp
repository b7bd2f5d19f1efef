/* ----------------------------------------------------------------------
   fracnet: fix pore/network (see fix_pore_network.h, docs/fix_pore_network.md
   and docs/physics-fluid.md).  Equation numbers are the reference paper's.
------------------------------------------------------------------------- */

#include "fix_pore_network.h"

#include "atom.h"
#include "bond.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"

#include "pore_flow_laws.h"
#include "pore_network_format.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <unordered_map>
#include <unordered_set>

using namespace LAMMPS_NS;
using namespace FixConst;
namespace PNF = PoreNetworkFormat;

namespace {

constexpr size_t CHUNK = 1 << 16;    // int64 values per broadcast while reading the file
constexpr int RESTART_VERSION = 4;
constexpr double RESTART_MAGIC = 7.0426e9;    // first word of the global restart block
constexpr int RESTART_FIXED = 23;             // global entries before the per-set inflows
constexpr long NO_ERROR = std::numeric_limits<long>::max();

// a ring step a -> b of pore p (the channel-ring consistency check)
struct StepKey {
  int64_t p, a, b;
  bool operator==(const StepKey &o) const { return p == o.p && a == o.a && b == o.b; }
};
struct StepHash {
  size_t operator()(const StepKey &k) const
  {
    uint64_t h = (uint64_t) k.p * 0x9E3779B97F4A7C15ULL;
    h ^= (uint64_t) k.a + 0x7F4A7C15ULL + (h << 6) + (h >> 2);
    h ^= (uint64_t) k.b + 0x165667B1ULL + (h << 6) + (h >> 2);
    return (size_t) h;
  }
};

}    // namespace

// records of pores / channels anchored on this rank while the file is read
struct FixPoreNetwork::PoreRecord {
  int64_t id;
  int line, local, slot, ringoff;
  int inj = -1, pfix = -1, p0set = -1, mark = -1;
  std::vector<int64_t> ring;
};

struct FixPoreNetwork::ChannelRecord {
  int64_t id, ti, tj, pl, pr, ancl, slotl, ancr, slotr;
  int local, slot;
};

/* ----------------------------------------------------------------------
   the solver's communication through the fix's slots: a solver index is an owned pore
   (own_index of a local atom's slot) or the ghost copy of slot s of ghost atom g,
   n_own + (g - nlocal) * wp + s
------------------------------------------------------------------------- */

class FixPoreNetwork::SlotExchange : public PoreFlow::Exchange {
 public:
  explicit SlotExchange(FixPoreNetwork *f) : fix(f) {}
  void forward(double *const *v, int nv) override
  {
    fix->comm_mode = COMM_SLOTS;
    fix->comm_vecs = v;
    fix->comm_nvec = nv;
    if (fix->cstats.on) fix->cstats.begin(true, nv * fix->wp);
    fix->comm->forward_comm(fix, nv * fix->wp);
  }
  void reverse(double *const *v, int nv) override
  {
    fix->comm_mode = COMM_SLOTS;
    fix->comm_vecs = v;
    fix->comm_nvec = nv;
    if (fix->cstats.on) fix->cstats.begin(false, nv * fix->wp);
    fix->comm->reverse_comm(fix, nv * fix->wp);
  }
  void sum(double *v, int n) override { reduce(v, n, MPI_SUM); }
  void max(double *v, int n) override { reduce(v, n, MPI_MAX); }

 private:
  FixPoreNetwork *fix;
  void reduce(double *v, int n, MPI_Op op)
  {
    if (n <= 0) return;
    MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, op, fix->world);
    if (fix->cstats.on) fix->cstats.collective((long) n * (long) sizeof(double));
  }
};

/* ---------------------------------------------------------------------- */

FixPoreNetwork::FixPoreNetwork(LAMMPS *lmp_, int narg, char **arg) :
    Fix(lmp_, narg, arg), pslot(nullptr), ringtag(nullptr), cslot(nullptr), ffluid(nullptr),
    fshear(nullptr), xref(nullptr), fpred(nullptr), nmax_alloc(0), out_epoch(nullptr),
    first_chan(nullptr), nchan_at(nullptr), epoch(0), flow_elapsed(0.0), comm_mode(COMM_SLOTS),
    comm_vecs(nullptr), comm_nvec(0), cs_step0(0), cs_updates(0), cs_rebuilds(0), cs_cg(0),
    cs_passes(0), open_types(nullptr), single_returns_force(0), force_source_reported(-1),
    callbacks(0), spring_reported(0)
{
  // system requirements (docs/fix_pore_network.md): 2D bonded disks in SI units
  if (!atom->style_match("bpm/sphere"))
    error->all(FLERR, "Fix pore/network requires atom_style bpm/sphere (2D bonded disks)");
  if (domain->dimension != 2)
    error->all(FLERR, "Fix pore/network requires dimension 2, got dimension {}", domain->dimension);
  if (strcmp(update->unit_style, "si") != 0)
    error->all(FLERR, "Fix pore/network requires units si, got units {}", update->unit_style);
  if (force->newton_bond)
    error->all(FLERR,
               "Fix pore/network requires newton_bond off (use 'newton on off'): both "
               "atoms of a bond must store it");
  if (!atom->tag_enable || atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "Fix pore/network requires atom IDs and an atom map");

  parse_args(narg, arg);

  vector_flag = 1;
  size_vector = NGLOBAL + (int) pressure_sets.size();
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 2;
  peratom_freq = 1;
  restart_global = 1;
  restart_peratom = 1;
  create_attribute = 1;    // atoms created later get empty slots (set_arrays)
  stores_ids = 1;
  // the fluid clock keeps the step of its last update: refuse reset_timestep
  time_depend = 1;

  initialized = 0;
  last_update_step = update->ntimestep;
  fluid_time = vol_injected = vol_stored = vol_outflow = vf_start = 0.0;
  n_unconverged = 0;
  dt_used = 0.0;
  pset_inflow.assign(pressure_sets.size(), 0.0);
  stat_buf.assign(16 + pressure_sets.size(), 0.0);
  stat_all.assign(16 + pressure_sets.size(), 0.0);
  p_max = p_mean = unfilled_total = vd_total = vf_total = spring_dt = 0.0;
  n_broken = n_unbonded = n_unsat = 0;
  cutoff_checked = 0;
  stats_stale = 1;
  ccw_error_line = NO_ERROR;
  last_update_time = 0.0;
  dt_last_update = update->dt;

  solver = std::make_unique<PoreFlow::Solver>(par);
  exchange = std::make_unique<SlotExchange>(this);
  solver->ex = exchange.get();
  for (const auto &s : inject_sets) solver->inject_q.push_back(s.value);
  for (const auto &s : pressure_sets) solver->fixed_p.push_back(s.value);

  read_network();

  if (fluid_every > 1 && par.model == PoreFlow::MODEL_MASS && !use_predictor && comm->me == 0)
    error->warning(FLERR,
                   "Fix pore/network: model mass with every {} and predictor no holds "
                   "the pressures for {} steps while the particles move: the fluid "
                   "spring Kf dVd/Vd lags and the coupling can be unstable "
                   "(docs/physics-fluid.md)",
                   fluid_every, fluid_every);
}

/* ---------------------------------------------------------------------- */

FixPoreNetwork::~FixPoreNetwork()
{
  if (copymode) return;
  if (callbacks) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(pslot);
  memory->destroy(ringtag);
  memory->destroy(cslot);
  memory->destroy(ffluid);
  memory->destroy(fshear);
  memory->destroy(xref);
  memory->destroy(fpred);
  memory->destroy(out_epoch);
  memory->destroy(first_chan);
  memory->destroy(nchan_at);
}

/* ---------------------------------------------------------------------- */

int FixPoreNetwork::setmask()
{
  int mask = 0;
  mask |= PRE_NEIGHBOR;
  mask |= POST_FORCE;
  return mask;
}

/* ---------------------------------------------------------------------- */

void FixPoreNetwork::arg_error(const std::string &msg)
{
  error->all(FLERR, "Fix pore/network: {}", msg);
}

void FixPoreNetwork::parse_args(int narg, char **arg)
{
  if (narg < 4) arg_error("missing network file: fix ID group pore/network FILE keyword value ...");
  network_file = arg[3];

  // the model sets the defaults of the keywords not given (docs/fix_pore_network.md): one
  // pass records what was given, the defaults follow after it
  par = PoreFlow::Parameters();
  bool scheme_given = false, expansion_given = false, cavitation_given = false;
  p0 = 0.0;
  fluid_every = 1;
  dt_fixed = 0.0;
  safety = 0.0;    // 0: implicit, one solve per update
  forces_flag = 1;
  max_substeps = 1000000;
  bond_force = BOND_FORCE_AUTO;
  single_force = SINGLE_FORCE_AUTO;
  use_predictor = 1;
  bool dt_auto_given = false;

  auto number = [&](int iarg, const char *kw) {
    if (iarg >= narg) arg_error(fmt::format("keyword {} is missing a value", kw));
    if (!utils::is_double(arg[iarg]))
      arg_error(fmt::format("keyword {} expects a number, got '{}'", kw, arg[iarg]));
    // checked before utils::numeric(), whose range error does not name the keyword
    if (!std::isfinite(std::strtod(arg[iarg], nullptr)))
      arg_error(fmt::format("keyword {} expects a finite number, got '{}'", kw, arg[iarg]));
    return utils::numeric(FLERR, arg[iarg], false, lmp);
  };
  auto positive = [&](int iarg, const char *kw, const char *what) {
    const double v = number(iarg, kw);
    if (!(v > 0.0)) arg_error(fmt::format("{} must be > 0, got {} {}", what, kw, arg[iarg]));
    return v;
  };
  auto integer = [&](int iarg, const char *kw, double lo, double hi) {
    const double v = number(iarg, kw);
    if (v < lo || v != std::floor(v) || v > hi)
      arg_error(
          fmt::format("{} must be an integer in [{:g}, {:g}], got {}", kw, lo, hi, arg[iarg]));
    return v;
  };
  auto yesno = [&](int iarg, const char *kw) {
    if (iarg >= narg) arg_error(fmt::format("keyword {} is missing a value", kw));
    // the words utils::logical() takes (yes/no, on/off, true/false, 1/0), checked here first
    // so that the message names the keyword
    static const char *const BOOLEANS[] = {"yes", "no", "on", "off", "true", "false", "1", "0"};
    for (const char *b : BOOLEANS)
      if (strcmp(arg[iarg], b) == 0) return utils::logical(FLERR, arg[iarg], false, lmp);
    arg_error(fmt::format("keyword {} expects yes or no, got '{}'", kw, arg[iarg]));
  };
  auto setname = [&](int iarg, const char *kw) {
    if (iarg >= narg) arg_error(fmt::format("keyword {} is missing a set name", kw));
    if (!PNF::valid_set_name(arg[iarg]))
      arg_error(fmt::format("keyword {}: invalid set name '{}'", kw, arg[iarg]));
    return std::string(arg[iarg]);
  };
  auto check_unique = [&](const std::string &name) {
    for (auto *list : {&inject_sets, &pressure_sets})
      for (const auto &s : *list)
        if (s.name == name)
          arg_error(fmt::format("set {} is given more than once to inject/pressure", name));
  };

  int iarg = 4;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    if (kw == "model") {
      if (iarg + 1 >= narg) arg_error("keyword model is missing a value");
      if (strcmp(arg[iarg + 1], "mass") == 0)
        par.model = PoreFlow::MODEL_MASS;
      else if (strcmp(arg[iarg + 1], "paper") == 0)
        par.model = PoreFlow::MODEL_PAPER;
      else
        arg_error(fmt::format("model must be mass or paper, got '{}'", arg[iarg + 1]));
      iarg += 2;
    } else if (kw == "viscosity") {
      par.mu = positive(iarg + 1, "viscosity", "viscosity");
      iarg += 2;
    } else if (kw == "bulk") {
      par.kf = positive(iarg + 1, "bulk", "fluid bulk modulus");
      iarg += 2;
    } else if (kw == "aperture") {
      par.a0 = positive(iarg + 1, "aperture", "initial aperture a0");
      par.f0 = positive(iarg + 2, "aperture", "reference force F0");
      iarg += 3;
    } else if (kw == "crack") {
      int k = iarg + 1;
      par.crack_law = PoreFlow::CRACK_PAPER;
      if (k < narg && strcmp(arg[k], "residual") == 0) {
        par.crack_law = PoreFlow::CRACK_RESIDUAL;
        k++;
      }
      const bool residual = par.crack_law == PoreFlow::CRACK_RESIDUAL;
      par.ac0 = positive(k, "crack", residual ? "residual aperture a_res" : "crack aperture ac0");
      par.lambda = number(k + 1, "crack");
      if (par.lambda < 0.0)
        arg_error(fmt::format("crack multiplier lambda must be >= 0, got {}", par.lambda));
      iarg = k + 2;
    } else if (kw == "expansion") {
      par.mexp = positive(iarg + 1, "expansion", "expansion constant m");
      expansion_given = true;
      iarg += 2;
    } else if (kw == "cavitation") {
      if (iarg + 1 >= narg) arg_error("keyword cavitation is missing a value");
      cavitation_given = true;
      if (strcmp(arg[iarg + 1], "none") == 0) {
        par.cavitation = false;
      } else {
        par.cavitation = true;
        par.p_cav = number(iarg + 1, "cavitation");
      }
      iarg += 2;
    } else if (kw == "p0") {
      if (iarg + 1 < narg && utils::is_double(arg[iarg + 1])) {
        p0 = number(iarg + 1, "p0");
        iarg += 2;
      } else {
        FluidSet s{setname(iarg + 1, "p0"), number(iarg + 2, "p0"), -1};
        p0_sets.push_back(s);
        iarg += 3;
      }
    } else if (kw == "every") {
      fluid_every = (int) integer(iarg + 1, "every", 1, 1e9);
      iarg += 2;
    } else if (kw == "dt") {
      if (iarg + 1 < narg && strcmp(arg[iarg + 1], "auto") == 0) {
        dt_fixed = 0.0;
        safety = positive(iarg + 2, "dt auto", "dt auto safety factor");
        // Eq. 19 is the stability limit of the explicit update: a factor above 1 diverges
        if (safety > 1.0)
          arg_error(fmt::format("dt auto: safety factor must be in (0, 1] (Eq. 19 is the "
                                "stability limit), got {}",
                                arg[iarg + 2]));
        dt_auto_given = true;
        iarg += 3;
      } else {
        dt_fixed = positive(iarg + 1, "dt", "fluid time step");
        iarg += 2;
      }
    } else if (kw == "scheme") {
      if (iarg + 1 >= narg) arg_error("keyword scheme is missing a value");
      if (strcmp(arg[iarg + 1], "implicit") == 0) {
        par.scheme = PoreFlow::SCHEME_IMPLICIT;
        scheme_given = true;
        iarg += 2;
      } else if (strcmp(arg[iarg + 1], "explicit") == 0) {
        par.scheme = PoreFlow::SCHEME_EXPLICIT;
        scheme_given = true;
        iarg += 2;
      } else if (strcmp(arg[iarg + 1], "limited") == 0) {
        par.scheme = PoreFlow::SCHEME_LIMITED;
        scheme_given = true;
        par.alpha = number(iarg + 2, "scheme limited");
        if (!(par.alpha > 0.0 && par.alpha <= 1.0))
          arg_error(fmt::format("scheme limited: safety factor alpha must be in (0, 1], got {}",
                                arg[iarg + 2]));
        iarg += 3;
      } else {
        arg_error(
            fmt::format("scheme must be implicit, explicit or limited, got '{}'", arg[iarg + 1]));
      }
    } else if (kw == "tolerance") {
      par.tol = positive(iarg + 1, "tolerance", "solver tolerance");
      if (par.tol >= 1.0)
        arg_error(fmt::format("solver tolerance must be < 1, got tolerance {}", arg[iarg + 1]));
      iarg += 2;
    } else if (kw == "predictor") {
      use_predictor = yesno(iarg + 1, "predictor");
      iarg += 2;
    } else if (kw == "precondition") {
      if (iarg + 1 >= narg) arg_error("keyword precondition is missing a value");
      if (strcmp(arg[iarg + 1], "ic") == 0)
        par.precondition = 1;
      else if (strcmp(arg[iarg + 1], "jacobi") == 0)
        par.precondition = 0;
      else
        arg_error(fmt::format("precondition must be ic or jacobi, got '{}'", arg[iarg + 1]));
      iarg += 2;
    } else if (kw == "max_iterations") {
      par.max_iter = (int) integer(iarg + 1, "max_iterations", 1, 1e9);
      iarg += 2;
    } else if (kw == "inject") {
      const std::string name = setname(iarg + 1, "inject");
      check_unique(name);
      const double q = number(iarg + 2, "inject");
      if (q < 0.0)
        arg_error(fmt::format("inject rate must be >= 0 (m^2/s per metre), got inject {} {}", name,
                              arg[iarg + 2]));
      inject_sets.push_back({name, q, -1});
      iarg += 3;
    } else if (kw == "pressure") {
      const std::string name = setname(iarg + 1, "pressure");
      check_unique(name);
      pressure_sets.push_back({name, number(iarg + 2, "pressure"), -1});
      iarg += 3;
    } else if (kw == "volume_change") {
      arg_error("keyword volume_change was replaced by 'model mass' (the default: fluid volume "
                "per pore, the pore-area change included) and 'model paper' (Eq. 12 as "
                "published); see docs/fix_pore_network.md");
    } else if (kw == "forces") {
      forces_flag = yesno(iarg + 1, "forces");
      iarg += 2;
    } else if (kw == "vd_floor") {
      par.vd_floor = positive(iarg + 1, "vd_floor", "pore area floor fraction");
      iarg += 2;
    } else if (kw == "bond_force") {
      if (iarg + 1 >= narg) arg_error("keyword bond_force is missing a value");
      if (strcmp(arg[iarg + 1], "auto") == 0)
        bond_force = BOND_FORCE_AUTO;
      else if (strcmp(arg[iarg + 1], "single") == 0)
        bond_force = BOND_FORCE_SINGLE;
      else
        arg_error(fmt::format("bond_force must be auto or single, got '{}'", arg[iarg + 1]));
      iarg += 2;
    } else if (kw == "single_force") {
      if (iarg + 1 >= narg) arg_error("keyword single_force is missing a value");
      if (strcmp(arg[iarg + 1], "auto") == 0)
        single_force = SINGLE_FORCE_AUTO;
      else if (strcmp(arg[iarg + 1], "fr") == 0)
        single_force = SINGLE_FORCE_FR;
      else if (strcmp(arg[iarg + 1], "f") == 0)
        single_force = SINGLE_FORCE_F;
      else
        arg_error(fmt::format("single_force must be auto, fr or f, got '{}'", arg[iarg + 1]));
      iarg += 2;
    } else if (kw == "comm_stats") {
      cstats.on = yesno(iarg + 1, "comm_stats");
      iarg += 2;
    } else if (kw == "max_substeps") {
      max_substeps = (long) integer(iarg + 1, "max_substeps", 1, 1e12);
      iarg += 2;
    } else {
      arg_error(fmt::format("unknown keyword '{}'", kw));
    }
  }
  const bool paper = par.model == PoreFlow::MODEL_PAPER;
  if (paper && cavitation_given)
    arg_error("keyword cavitation needs model mass (model paper has no fluid volume)");
  if (!scheme_given) par.scheme = paper ? PoreFlow::SCHEME_LIMITED : PoreFlow::SCHEME_IMPLICIT;
  if (!expansion_given) par.mexp = paper ? 1.2 : 1.0;
  if (!cavitation_given) par.cavitation = !paper;
  if (par.cavitation && !(par.p_cav > -par.kf))
    arg_error(fmt::format("cavitation pressure {:g} must be above -Kf = {:g} (the state "
                          "equation needs a positive saturated volume)",
                          par.p_cav, -par.kf));
  if (par.scheme == PoreFlow::SCHEME_IMPLICIT && dt_auto_given)
    arg_error("dt auto sets the substep from Eq. 19, the explicit stability limit: it needs "
              "scheme explicit or limited (scheme implicit takes dt DT or one step per update)");
  if (par.scheme == PoreFlow::SCHEME_IMPLICIT && !dt_auto_given) safety = 0.0;
  if (par.model != PoreFlow::MODEL_MASS || fluid_every == 1) use_predictor = 0;
  if (par.scheme != PoreFlow::SCHEME_IMPLICIT && dt_fixed == 0.0 && safety == 0.0) safety = 0.5;
  if (par.cavitation) {
    for (const auto &s : p0_sets)
      if (s.value < par.p_cav)
        arg_error(fmt::format("p0 {} {:g} is below the cavitation pressure {:g}", s.name, s.value,
                              par.p_cav));
    if (p0 < par.p_cav)
      arg_error(fmt::format("p0 {:g} is below the cavitation pressure {:g}", p0, par.p_cav));
    // a reservoir below p_cav would drain unsaturated pores, which sit at p_cav, below empty
    for (const auto &s : pressure_sets)
      if (s.value < par.p_cav)
        arg_error(fmt::format("pressure {} {:g} is below the cavitation pressure {:g} (no "
                              "liquid is below it; lower it with cavitation P or use "
                              "cavitation none)",
                              s.name, s.value, par.p_cav));
  }
}

/* ----------------------------------------------------------------------
   collective: the lowest line number over all ranks wins; its rank's message is shown
------------------------------------------------------------------------- */

void FixPoreNetwork::raise_first_error(long line, const std::string &msg)
{
  struct {
    long value;
    int rank;
  } mine{line, comm->me}, first{0, 0};
  MPI_Allreduce(&mine, &first, 1, MPI_LONG_INT, MPI_MINLOC, world);
  if (cstats.on) cstats.collective((long) sizeof(mine));
  if (first.value == NO_ERROR) return;
  std::string text = msg;
  int len = (int) text.size();
  MPI_Bcast(&len, 1, MPI_INT, first.rank, world);
  text.resize(len);
  MPI_Bcast(&text[0], len, MPI_CHAR, first.rank, world);
  error->all(FLERR, "Fix pore/network: {}", text);
}

/* ----------------------------------------------------------------------
   read the network file (docs/network-format.md, PoreNetworkFormat::Reader): rank 0 reads
   and broadcasts chunks; every rank keeps what is anchored on its own atoms (pores: lowest
   ring ID; channels: lower ID of the pair) and checks what needs atoms
------------------------------------------------------------------------- */

void FixPoreNetwork::read_network()
{
  const int me = comm->me;
  const int nlocal = atom->nlocal;
  std::unique_ptr<PNF::Reader> rd;
  long eline = NO_ERROR;    // rank 0's first parse error
  std::string emsg;
  auto reader_failed = [&]() {
    if (rd && !rd->ok() && eline == NO_ERROR) {
      eline = rd->error_line();
      emsg = rd->error_message();
    }
  };
  auto local_index = [&](int64_t tag) -> int {
    if (tag < 1 || tag > (int64_t) atom->map_tag_max) return -1;
    const int i = atom->map((tagint) tag);
    return (i >= 0 && i < nlocal) ? i : -1;
  };

  // ---- header
  int64_t header[3] = {0, 0, 0};
  if (me == 0) {
    rd = std::make_unique<PNF::Reader>(network_file);
    PNF::Header h;
    if (rd->read_header(h)) {
      header[0] = h.pores;
      header[1] = h.channels;
      header[2] = h.sets;
    }
    reader_failed();
  }
  raise_first_error(eline, emsg);
  MPI_Bcast(header, 3, MPI_INT64_T, 0, world);
  npores_total = header[0];
  nchannels_total = header[1];
  const int64_t nsets = header[2];

  std::vector<PoreRecord> pores;
  std::unordered_map<int64_t, int> pore_lookup;
  std::vector<int> npore_at(nlocal, 0), nring_at(nlocal, 0), nchan(nlocal, 0);
  std::vector<int64_t> buf;
  double extent = 0.0;
  double **x = atom->x;

  auto broadcast = [&](std::vector<int64_t> &b) {
    int64_t n = (int64_t) b.size();
    MPI_Bcast(&n, 1, MPI_INT64_T, 0, world);
    b.resize(n);
    if (n) MPI_Bcast(b.data(), (int) n, MPI_INT64_T, 0, world);
  };

  // ---- pores: records [line, id, n, ring...]
  int64_t done = 0;
  PNF::Pore pore;
  while (done < npores_total) {
    buf.clear();
    if (me == 0 && eline == NO_ERROR) {
      while (buf.size() < CHUNK) {
        if (!rd->read_pore(pore)) break;
        buf.push_back(pore.line);
        buf.push_back(pore.id);
        buf.push_back((int64_t) pore.ring.size());
        buf.insert(buf.end(), pore.ring.begin(), pore.ring.end());
        if (pore.id == npores_total) break;
      }
      reader_failed();
    }
    broadcast(buf);

    // existence and position of every ring atom (its owner contributes)
    size_t nent = 0;
    for (size_t k = 0; k < buf.size(); k += 3 + buf[k + 2]) nent += buf[k + 2];
    std::vector<double> found(3 * nent, 0.0), total(3 * nent, 0.0);
    size_t e = 0;
    for (size_t k = 0; k < buf.size(); k += 3 + buf[k + 2])
      for (int64_t m = 0; m < buf[k + 2]; m++, e++) {
        const int i = local_index(buf[k + 3 + m]);
        if (i >= 0) {
          found[3 * e] = 1.0;
          found[3 * e + 1] = x[i][0];
          found[3 * e + 2] = x[i][1];
        }
      }
    if (nent) MPI_Allreduce(found.data(), total.data(), 3 * nent, MPI_DOUBLE, MPI_SUM, world);

    long cline = NO_ERROR;
    std::string cmsg;
    e = 0;
    for (size_t k = 0; k < buf.size() && cline == NO_ERROR; k += 3 + buf[k + 2]) {
      const int line = (int) buf[k];
      const int64_t pid = buf[k + 1];
      const int n = (int) buf[k + 2];
      const int64_t *ring = &buf[k + 3];
      const size_t e0 = e;
      e += n;
      for (int m = 0; m < n; m++)
        if (total[3 * (e0 + m)] == 0.0) {
          cline = line;
          cmsg = fmt::format("{}:{}: pore {}: atom ID {} does not exist", network_file, line, pid,
                             ring[m]);
          break;
        }
      if (cline != NO_ERROR) break;
      // ring geometry at load: unwrapped relative to its first atom
      std::vector<double> rx(n), ry(n);
      for (int m = 0; m < n; m++) {
        double dx = total[3 * (e0 + m) + 1] - total[3 * e0 + 1];
        double dy = total[3 * (e0 + m) + 2] - total[3 * e0 + 2];
        double dz = 0.0;
        domain->minimum_image(FLERR, dx, dy, dz);
        rx[m] = dx;
        ry[m] = dy;
      }
      const int64_t anchor = *std::min_element(ring, ring + n);
      const int ka = (int) (std::min_element(ring, ring + n) - ring);
      double twice_area = 0.0;
      for (int m = 0; m < n; m++) {
        const int q = (m + 1) % n;
        twice_area += rx[m] * ry[q] - rx[q] * ry[m];
        // the anchor's rank needs every ring atom: the reach from the anchor (linear in n)
        extent = std::max(extent, std::hypot(rx[m] - rx[ka], ry[m] - ry[ka]));
      }
      // checked at the first setup only: a restarted run may hold inverted (crushed) pores
      if (!(twice_area > 0.0) && line < ccw_error_line) {
        ccw_error_line = line;
        ccw_error_msg = fmt::format("{}:{}: pore {}: the ring is not a counter-clockwise walk "
                                    "(signed polygon area {:.6g} m^2 at the current positions)",
                                    network_file, line, pid, 0.5 * twice_area);
      }
      const int i = local_index(anchor);
      if (i >= 0) {
        PoreRecord rec;
        rec.id = pid;
        rec.line = line;
        rec.local = i;
        rec.slot = npore_at[i]++;
        rec.ringoff = nring_at[i];
        nring_at[i] += n;
        rec.ring.assign(ring, ring + n);
        pore_lookup[pid] = (int) pores.size();
        pores.push_back(std::move(rec));
      }
      done++;
    }
    raise_first_error(std::min(cline, eline), cline <= eline ? cmsg : emsg);
  }

  // ring steps of the local pores, for the channel consistency check (linear in the rings)
  std::unordered_set<StepKey, StepHash> steps;
  for (const auto &p : pores) {
    const size_t n = p.ring.size();
    for (size_t m = 0; m < n; m++) steps.insert({p.id, p.ring[m], p.ring[(m + 1) % n]});
  }

  // ---- channels: records [line, id, i, j, left, right]
  if (me == 0 && eline == NO_ERROR) {
    rd->begin_channels();
    reader_failed();
  }
  raise_first_error(eline, emsg);

  std::vector<ChannelRecord> channels;
  std::unordered_set<uint64_t> pairs;
  PNF::Channel chrec;
  done = 0;
  while (done < nchannels_total) {
    buf.clear();
    if (me == 0 && eline == NO_ERROR) {
      while (buf.size() < CHUNK) {
        if (!rd->read_channel(chrec)) break;
        buf.insert(buf.end(),
                   {chrec.line, chrec.id, chrec.atom_i, chrec.atom_j, chrec.left, chrec.right});
        if (chrec.id == nchannels_total) break;
      }
      reader_failed();
    }
    broadcast(buf);

    // the owner of each pore resolves its anchor and slot and checks the ring step; the
    // owners of the two atoms say that they exist
    const size_t nrec = buf.size() / 6;
    std::vector<int64_t> mine(8 * nrec, 0), all(8 * nrec, 0);
    for (size_t r = 0; r < nrec; r++) {
      const int64_t *v = &buf[6 * r + 1];
      for (int side = 0; side < 2; side++) {
        const int64_t pid = v[3 + side];
        if (pid == 0) continue;
        auto it = pore_lookup.find(pid);
        if (it == pore_lookup.end()) continue;
        const PoreRecord &p = pores[it->second];
        const int64_t a = side == 0 ? v[1] : v[2], b = side == 0 ? v[2] : v[1];
        const bool step = steps.count({pid, a, b}) > 0;
        mine[8 * r + 3 * side] = *std::min_element(p.ring.begin(), p.ring.end());
        mine[8 * r + 3 * side + 1] = p.slot;
        mine[8 * r + 3 * side + 2] = step ? 1 : 2;
      }
      mine[8 * r + 6] = local_index(v[1]) >= 0 ? 1 : 0;
      mine[8 * r + 7] = local_index(v[2]) >= 0 ? 1 : 0;
    }
    if (nrec) MPI_Allreduce(mine.data(), all.data(), 8 * nrec, MPI_INT64_T, MPI_SUM, world);

    long cline = NO_ERROR;
    std::string cmsg;
    for (size_t r = 0; r < nrec && cline == NO_ERROR; r++) {
      const int line = (int) buf[6 * r];
      const int64_t *v = &buf[6 * r + 1];
      for (int side = 0; side < 2 && cline == NO_ERROR; side++) {
        if (all[8 * r + 6 + side] == 0) {
          cline = line;
          cmsg = fmt::format("{}:{}: channel {}: atom ID {} does not exist", network_file, line,
                             v[0], v[1 + side]);
        }
      }
      for (int side = 0; side < 2 && cline == NO_ERROR; side++) {
        if (v[3 + side] == 0 || all[8 * r + 3 * side + 2] == 1) continue;
        const int64_t a = side == 0 ? v[1] : v[2], b = side == 0 ? v[2] : v[1];
        cline = line;
        cmsg =
            fmt::format("{}:{}: channel {}: step {}->{} is not in the ring of its {} pore {}",
                        network_file, line, v[0], a, b, side == 0 ? "left" : "right", v[3 + side]);
      }
      if (cline != NO_ERROR) break;
      const int64_t lo = std::min(v[1], v[2]), hi = std::max(v[1], v[2]);
      const int i = local_index(lo);
      if (i >= 0) {
        // both IDs exist, so they fit in 32 bits (LAMMPS tagint)
        const uint64_t key = ((uint64_t) lo << 32) | (uint64_t) hi;
        if (!pairs.insert(key).second) {
          cline = line;
          cmsg = fmt::format("{}:{}: channel {}: atom pair ({}, {}) appears more than once",
                             network_file, line, v[0], lo, hi);
          break;
        }
        ChannelRecord rec{v[0],           v[1],       v[2],           v[3],
                          v[4],           all[8 * r], all[8 * r + 1], all[8 * r + 3],
                          all[8 * r + 4], i,          nchan[i]++};
        channels.push_back(rec);
      }
      done++;
    }
    // local errors (duplicates) differ between ranks: the lowest line wins
    raise_first_error(std::min(cline, eline), cline <= eline ? cmsg : emsg);
  }
  pairs.clear();
  steps.clear();

  // ---- sets
  if (me == 0 && eline == NO_ERROR) {
    rd->begin_sets();
    reader_failed();
  }
  raise_first_error(eline, emsg);

  std::vector<std::string> file_sets;
  std::vector<int64_t> pending;    // rank 0: IDs of the current line not yet sent
  for (int64_t s = 0; s < nsets; s++) {
    // set header: [line, count, name...]
    buf.clear();
    if (me == 0 && eline == NO_ERROR) {
      std::string name;
      int64_t count = 0;
      int line = 0;
      if (rd->read_set_header(name, count, line)) {
        buf.push_back(line);
        buf.push_back(count);
        for (char ch : name) buf.push_back(ch);
      }
      reader_failed();
    }
    raise_first_error(eline, emsg);
    broadcast(buf);
    const int64_t count = buf[1];
    std::string name;
    for (size_t k = 2; k < buf.size(); k++) name += (char) buf[k];
    file_sets.push_back(name);

    // which of the fix's sets is it?
    int inj = -1, pfix = -1, p0s = -1;
    for (size_t k = 0; k < inject_sets.size(); k++)
      if (inject_sets[k].name == name) {
        inj = (int) k;
        inject_sets[k].count = count;
      }
    for (size_t k = 0; k < pressure_sets.size(); k++)
      if (pressure_sets[k].name == name) {
        pfix = (int) k;
        pressure_sets[k].count = count;
      }
    for (size_t k = 0; k < p0_sets.size(); k++)
      if (p0_sets[k].name == name) {
        p0s = (int) k;
        p0_sets[k].count = count;
      }

    // IDs in chunks: [line, id] pairs; one line's IDs go out together
    int64_t sent = 0;
    while (sent < count) {
      buf.clear();
      if (me == 0 && eline == NO_ERROR) {
        while (sent + (int64_t) (buf.size() / 2) < count && buf.size() < CHUNK) {
          pending.clear();
          if (!rd->read_set_line(pending)) break;
          buf.insert(buf.end(), pending.begin(), pending.end());
        }
        reader_failed();
      }
      raise_first_error(eline, emsg);
      broadcast(buf);
      long cline = NO_ERROR;
      std::string cmsg;
      for (size_t k = 0; k + 1 < buf.size(); k += 2) {
        auto it = pore_lookup.find(buf[k + 1]);
        if (it == pore_lookup.end()) continue;
        PoreRecord &p = pores[it->second];
        if (p.mark == (int) s) {
          if (cline == NO_ERROR) {
            cline = (long) buf[k];
            cmsg =
                fmt::format("{}:{}: set {} repeats a pore ({})", network_file, buf[k], name, p.id);
          }
          continue;
        }
        p.mark = (int) s;
        if (inj >= 0 || pfix >= 0) {
          if (p.inj >= 0 || p.pfix >= 0) {
            const std::string other = p.inj >= 0 ? inject_sets[p.inj].name
                                                 : pressure_sets[p.pfix].name;
            if (cline == NO_ERROR) {
              cline = (long) buf[k];
              cmsg = fmt::format("pore {} is in set {} and in set {}: the sets given to inject "
                                 "and pressure must not overlap",
                                 p.id, other, name);
            }
          }
          if (inj >= 0) p.inj = inj;
          if (pfix >= 0) p.pfix = pfix;
        }
        if (p0s > p.p0set) p.p0set = p0s;    // the later p0 keyword wins
      }
      sent += (int64_t) (buf.size() / 2);
      raise_first_error(cline, cmsg);
      if (buf.empty()) break;    // (an error above stops every rank before this)
    }
  }
  if (me == 0 && eline == NO_ERROR) {
    rd->finish();
    reader_failed();
  }
  raise_first_error(eline, emsg);
  rd.reset();

  // ---- sets named by the fix
  std::string available;
  for (const auto &n : file_sets) available += (available.empty() ? "" : " ") + n;
  if (available.empty()) available = "none";
  for (auto *list : {&inject_sets, &pressure_sets, &p0_sets}) {
    const char *kw = list == &inject_sets ? "inject" : (list == &pressure_sets ? "pressure" : "p0");
    for (const auto &s : *list) {
      if (s.count < 0)
        error->all(FLERR, "Fix pore/network: {} set {} is not in network file {} (its sets: {})",
                   kw, s.name, network_file, available);
      if (s.count == 0 && list != &p0_sets)
        error->all(FLERR, "Fix pore/network: {} set {} in network file {} is empty", kw, s.name,
                   network_file);
    }
  }

  double ext;
  MPI_Allreduce(&extent, &ext, 1, MPI_DOUBLE, MPI_MAX, world);
  ring_extent = ext;

  // ---- slot widths: global maxima over the atoms
  int wl[3] = {1, 1, 1}, wg[3];
  for (int i = 0; i < nlocal; i++) {
    wl[0] = std::max(wl[0], npore_at[i]);
    wl[1] = std::max(wl[1], nring_at[i]);
    wl[2] = std::max(wl[2], nchan[i]);
  }
  MPI_Allreduce(wl, wg, 3, MPI_INT, MPI_MAX, world);
  wp = wg[0];
  wr = wg[1];
  wc = wg[2];
  comm_forward = std::max(3 * wp, 2);    // three solver vectors, or a reference position
  comm_reverse = std::max(3 * wp, 5);    // three solver vectors, or forces + stiffness
  maxexchange = wp * NPF + wr + wc * NCF + 7;

  allocate_slots(pores, channels);
}

/* ---------------------------------------------------------------------- */

void FixPoreNetwork::allocate_slots(const std::vector<PoreRecord> &pores,
                                    const std::vector<ChannelRecord> &channels)
{
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  callbacks = 1;
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);

  for (const auto &p : pores) {
    double *s = &pslot[p.local][p.slot * NPF];
    s[P_ID] = (double) p.id;
    double pressure = p0;
    if (p.p0set >= 0) pressure = p0_sets[p.p0set].value;
    if (p.pfix >= 0) pressure = pressure_sets[p.pfix].value;
    s[P_PRESS] = pressure;
    s[P_INJ] = p.inj;
    s[P_FIX] = p.pfix;
    s[P_RINGOFF] = p.ringoff;
    s[P_RINGLEN] = (double) p.ring.size();
    for (size_t k = 0; k < p.ring.size(); k++) ringtag[p.local][p.ringoff + k] = (double) p.ring[k];
  }
  for (const auto &c : channels) {
    double *s = &cslot[c.local][c.slot * NCF];
    s[C_ID] = (double) c.id;
    s[C_TAGI] = (double) c.ti;
    s[C_TAGJ] = (double) c.tj;
    s[C_PL] = (double) c.pl;
    s[C_ANCL] = (double) c.ancl;
    s[C_SLOTL] = (double) c.slotl;
    s[C_PR] = (double) c.pr;
    s[C_ANCR] = (double) c.ancr;
    s[C_SLOTR] = (double) c.slotr;
    s[C_STATE] = UNDETERMINED;
  }
}

/* ---------------------------------------------------------------------- */

void FixPoreNetwork::init()
{
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Fix pore/network does not support run_style respa");
  if (force->newton_bond)
    error->all(FLERR, "Fix pore/network requires newton_bond off (use 'newton on off')");
  // the counts are read off the swaps of CommBrick (comm_stats.h)
  if (cstats.on && comm->style != Comm::BRICK)
    error->all(FLERR,
               "Fix pore/network: comm_stats yes counts the swaps of comm_style brick, this "
               "run has comm_style tiled");
  // two fixes on one network would each move the same fluid
  for (const auto &f : modify->get_fix_by_style("^pore/network$"))
    if (f != this && static_cast<FixPoreNetwork *>(f)->network_file == network_file)
      error->all(FLERR,
                 "Fix pore/network: fixes {} and {} both use network file {}: one fix per "
                 "network",
                 std::min<std::string>(f->id, id), std::max<std::string>(f->id, id), network_file);
  open_types = nullptr;
  single_returns_force = 0;
  if (force->bond) {
    int dim = 0;
    open_types = static_cast<int *>(force->bond->extract("fracnet_open_types", dim));
    if (open_types && dim != 1)
      error->all(FLERR,
                 "Fix pore/network: bond style {} returns fracnet_open_types with dim {} "
                 "(expected 1)",
                 force->bond_style, dim);
    // How fforce of Bond::single() gives the normal force: F = fforce r is the LAMMPS
    // convention (bpm/spring, fracnet's styles); bpm/rotational returns the force itself
    // (checked against compute bond/local on LAMMPS 22 Jul 2025).  `single_force auto`
    // applies that finding only on the LAMMPS version it was made on; elsewhere the user
    // says which convention holds (docs/fix_pore_network.md).
    if (single_force == SINGLE_FORCE_AUTO) {
      constexpr int BPM_ROTATIONAL_CHECKED = 20250722;
      const bool bpm_rot = utils::strmatch(force->bond_style, "^bpm/rotational");
      if (bpm_rot && lmp->num_ver != BPM_ROTATIONAL_CHECKED)
        error->all(FLERR,
                   "Fix pore/network: the force convention of Bond::single() of bond style "
                   "{} was checked on LAMMPS 22 Jul 2025, this is LAMMPS {}: check it (compute "
                   "bond/local) and give single_force f (single() returns the force) or fr "
                   "(force / r)",
                   force->bond_style, lmp->version);
      single_returns_force = bpm_rot ? 1 : 0;
    } else {
      single_returns_force = single_force == SINGLE_FORCE_F ? 1 : 0;
    }
    // say once where the normal forces of intact bonds come from (docs/fix_pore_network.md)
    int dim_fn = -1;
    const bool published = force->bond->extract("fracnet_normal_force", dim_fn) && dim_fn == 2;
    const int source = (bond_force == BOND_FORCE_AUTO && published) ? 1 : 0;
    if (comm->me == 0 && source != force_source_reported)
      utils::logmesg(lmp, "Fix pore/network: normal forces of intact bonds: {}\n",
                     source ? fmt::format("published by bond style {} (fracnet_normal_force)",
                                          force->bond_style)
                            : fmt::format("Bond::single() of bond style {}", force->bond_style));
    force_source_reported = source;
  } else if (atom->nbonds > 0) {
    error->all(FLERR,
               "Fix pore/network: the system has bonds but no bond style: the apertures "
               "of intact bonds (Eq. 8-9) need the bond force");
  }
}

/* ----------------------------------------------------------------------
   reneighboring: the solver's view of the owned pores and channels (closest images)
------------------------------------------------------------------------- */

void FixPoreNetwork::setup_pre_neighbor()
{
  build_lists();
}

void FixPoreNetwork::pre_neighbor()
{
  build_lists();
}

int FixPoreNetwork::slot_index(int i, int s) const
{
  const int nlocal = atom->nlocal;
  if (i < nlocal) return own_index[i * wp + s];
  return solver->net.n_own + (i - nlocal) * wp + s;
}

void FixPoreNetwork::build_lists()
{
  const int nlocal = atom->nlocal, nghost = atom->nghost;
  cstats.site = CommStats::REBUILD;
  if (cstats.on) cs_rebuilds++;
  // a lost atom would look like a ring atom out of ghost range: say what happened instead
  bigint nme = nlocal, nall = 0;
  MPI_Allreduce(&nme, &nall, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (cstats.on) cstats.collective((long) sizeof(bigint));
  if (nall != atom->natoms)
    error->all(FLERR,
               "Fix pore/network: {} atoms were lost (unstable dynamics, or atoms left "
               "a non-periodic box): the pore network needs every ring atom",
               atom->natoms - nall);
  sync_all_outputs();    // the atoms that did not move still have their rows of the old plan
  const tagint *tag = atom->tag;

  // A missing atom is reported collectively after the lists (rank 0 prints it): an
  // error->one() on another rank could lose its message to MPI_Abort under load.
  long missing = NO_ERROR;
  std::string missing_msg;
  auto find = [&](int i, double t, const char *what, double owner_id) {
    const tagint tg = (tagint) t;
    int j = (tg >= 1 && tg <= atom->map_tag_max) ? atom->map(tg) : -1;
    if (j < 0) {
      if (missing == NO_ERROR)
        missing_msg = fmt::format(
            "atom {} of {} {} (stored on atom {}) is neither local nor a ghost on rank {}: the "
            "ghost cutoff is too short for this network; use 'comm_modify cutoff {:.6g}' or "
            "larger (largest anchor-to-ring distance {:.6g} m at load)",
            tg, what, (long) owner_id, tag[i], comm->me, ring_extent + neighbor->skin, ring_extent);
      missing = 0;
      return i;    // a placeholder: the error below stops the run before any use
    }
    return domain->closest_image(i, j);
  };

  // owned pores first: their solver indices
  PoreFlow::Solver &sv = *solver;
  own_index.assign((size_t) nlocal * wp, -1);
  pore_plan.clear();
  int n_own = 0;
  for (int i = 0; i < nlocal; i++)
    for (int s = 0; s < wp; s++)
      if (pslot[i][s * NPF + P_ID] > 0.0) {
        own_index[i * wp + s] = n_own++;
        pore_plan.push_back({i, s});
      }
  sv.net.clear(n_own + nghost * wp);
  for (const auto &q : pore_plan) {
    const double *p = &pslot[q.i][q.s * NPF];
    const int off = (int) p[P_RINGOFF], n = (int) p[P_RINGLEN];
    ring_scratch.resize(n);
    for (int k = 0; k < n; k++) ring_scratch[k] = find(q.i, ringtag[q.i][off + k], "pore", p[P_ID]);
    sv.net.add_pore((int) p[P_FIX], (int) p[P_INJ], ring_scratch.data(), n);
  }

  chan_plan.clear();
  for (int i = 0; i < nlocal; i++) {
    first_chan[i] = (int) chan_plan.size();
    for (int s = 0; s < wc; s++) {
      const double *c = &cslot[i][s * NCF];
      if (c[C_ID] <= 0.0) continue;
      ChannelPlan q;
      const bool owner_is_i = (tagint) c[C_TAGI] == tag[i];
      q.i = i;
      q.j = find(i, owner_is_i ? c[C_TAGJ] : c[C_TAGI], "channel", c[C_ID]);
      q.s = s;
      q.bond = -1;
      q.state = (int) c[C_STATE];
      const int al = c[C_PL] > 0 ? find(i, c[C_ANCL], "channel", c[C_ID]) : -1;
      const int ar = c[C_PR] > 0 ? find(i, c[C_ANCR], "channel", c[C_ID]) : -1;
      const int left = al < 0 ? -1 : slot_index(al, (int) c[C_SLOTL]);
      const int right = ar < 0 ? -1 : slot_index(ar, (int) c[C_SLOTR]);
      // file orientation: pore_left lies on the left of atom_i -> atom_j
      sv.net.add_channel(owner_is_i ? q.i : q.j, owner_is_i ? q.j : q.i, left, right);
      chan_plan.push_back(q);
    }
    nchan_at[i] = (int) chan_plan.size() - first_chan[i];
  }
  raise_first_error(missing, missing_msg);    // collective: every rank builds its lists

  // the solver's state of the owned pores comes from the slots
  sv.resize();
  for (int k = 0; k < n_own; k++) {
    const double *p = &pslot[pore_plan[k].i][pore_plan[k].s * NPF];
    sv.P[k] = p[P_PRESS];
    sv.Vf[k] = p[P_VF];
    sv.Vd[k] = p[P_VD];
    sv.ncrack[k] = p[P_NCRACK];
    sv.cx[k] = p[P_CX];
    sv.cy[k] = p[P_CY];
  }
  for (size_t c = 0; c < chan_plan.size(); c++) sv.ch_state[c] = chan_plan[c].state;
  // the channel outputs of the old plan were written into the slots above (sync_all_outputs)
  // and stay there until the next geometry() starts a new epoch
  list_force_atoms();    // atoms were reordered (the stored forces moved with them)
  // the predictor needs the force directions at the reference positions (the solver's
  // per-visit arrays were rebuilt with the lists): the ghosts get their reference positions,
  // then the same gradients as at the last update
  if (predictor_active()) {
    comm_mode = COMM_XREF;
    if (cstats.on) cstats.begin(true, 2);
    comm->forward_comm(this, 2);
    // each visit relative to the first of its ring, as at the update (minimum image: an
    // atom that wrapped around a periodic boundary since keeps its unwrapped reference)
    const int *ptr = sv.net.ring_ptr.data();
    for (int p = 0; p < sv.net.n_own; p++) {
      const int *idx = &sv.net.ring_atom[ptr[p]];
      for (int v = 0; v < ptr[p + 1] - ptr[p]; v++) {
        double d[3] = {xref[idx[v]][0] - xref[idx[0]][0], xref[idx[v]][1] - xref[idx[0]][1], 0.0};
        if (v > 0) domain->minimum_image(FLERR, d[0], d[1], d[2]);
        sv.vis_ref[2 * (ptr[p] + v)] = d[0];
        sv.vis_ref[2 * (ptr[p] + v) + 1] = d[1];
      }
    }
    sv.linearize(atom->radius);
  }
}

/* ----------------------------------------------------------------------
   write the outputs of the last update of local atom i's channels into its slots (see the
   header: they migrate and go to restart files from there)
------------------------------------------------------------------------- */

void FixPoreNetwork::sync_outputs(int i)
{
  if (out_epoch[i] == epoch) return;
  out_epoch[i] = epoch;
  if (i >= atom->nlocal) return;
  const PoreFlow::Solver &sv = *solver;
  const int k0 = first_chan[i], k1 = k0 + nchan_at[i];
  for (int k = k0; k < k1; k++) {
    const ChannelPlan &q = chan_plan[k];
    double *c = &cslot[i][q.s * NCF];
    c[C_APER] = sv.ch_aper[k];
    c[C_LEN] = sv.ch_len[k];
    c[C_FORCE] = q.state == INTACT ? sv.ch_force[k] : 0.0;
    c[C_XM] = sv.ch_xm[k];
    c[C_YM] = sv.ch_ym[k];
    c[C_COND] = sv.ch_cond[k];
    c[C_FLOW] = flow_elapsed > 0.0 ? sv.ch_vol[k] / flow_elapsed : 0.0;
  }
}

void FixPoreNetwork::sync_all_outputs()
{
  if (!first_chan) return;
  if ((int) solver->ch_aper.size() < (int) chan_plan.size()) return;
  for (int i = 0; i < atom->nlocal; i++) sync_outputs(i);
}

/* ---------------------------------------------------------------------- */

void FixPoreNetwork::post_run()
{
  sync_all_outputs();    // commands between runs (write_data, delete_atoms, ...) see them
  if (cstats.on) report_comm_stats();
}

/* ----------------------------------------------------------------------
   comm_stats yes: rank 0 prints every rank's counts of the run (lines starting with
   "comm_stats", read by fracnet.bench.comm_model; format in docs/fix_pore_network.md)
------------------------------------------------------------------------- */

void FixPoreNetwork::report_comm_stats()
{
  using namespace CommStats;
  constexpr int NEXTRA = 3;    // owned atoms, ghost atoms, owned pores
  constexpr int NROW = NSITE * NFIELD + NEXTRA;
  std::vector<long> mine(NROW), all(comm->me == 0 ? (size_t) NROW * comm->nprocs : 1);
  cstats.flatten(mine.data());
  mine[NSITE * NFIELD] = atom->nlocal;
  mine[NSITE * NFIELD + 1] = atom->nghost;
  mine[NSITE * NFIELD + 2] = solver->net.n_own;
  MPI_Gather(mine.data(), NROW, MPI_LONG, all.data(), NROW, MPI_LONG, 0, world);
  if (comm->me != 0) return;
  std::string out = fmt::format(
      "comm_stats run steps {} updates {} cg_iterations {} active_passes {} rebuilds {} ranks "
      "{} grid {}x{}x{} cutghost {:.6g} {:.6g} box {:.6g} {:.6g} natoms {} wp {} every {} "
      "ghost_velocity {}\n",
      update->ntimestep - cs_step0, cs_updates, cs_cg, cs_passes, cs_rebuilds, comm->nprocs,
      comm->procgrid[0], comm->procgrid[1], comm->procgrid[2], comm->cutghost[0], comm->cutghost[1],
      domain->xprd, domain->yprd, atom->natoms, wp, fluid_every, comm->ghost_velocity);
  out += "comm_stats columns rank site forward reverse swaps remote messages bytes fwd_atoms "
         "rev_atoms recv_messages recv_bytes collectives coll_bytes migrated migrate_bytes\n";
  constexpr long B = (long) sizeof(double);
  for (int r = 0; r < comm->nprocs; r++) {
    const long *row = &all[(size_t) r * NROW];
    for (int k = 0; k < NSITE; k++) {
      const Tally t = Counter::unflatten(&row[k * NFIELD]);
      out += fmt::format("comm_stats row {:4d} {:9s} {:8d} {:8d} {:9d} {:9d} {:9d} {:12d} {:10d} "
                         "{:10d} {:9d} {:12d} {:8d} {:10d} {:7d} {:10d}\n",
                         r, SITE_NAMES[k], t.forward, t.reverse, t.swaps, t.remote, t.messages,
                         t.values * B, t.fwd_atoms, t.rev_atoms, t.recv_messages, t.recv_values * B,
                         t.collectives, t.coll_bytes, t.migrated, t.migrate_values * B);
    }
    out += fmt::format("comm_stats atoms {:4d} nlocal {} nghost {} pores {}\n", r,
                       row[NSITE * NFIELD], row[NSITE * NFIELD + 1], row[NSITE * NFIELD + 2]);
  }
  utils::logmesg(lmp, out);
}

/* ---------------------------------------------------------------------- */

void FixPoreNetwork::setup(int vflag)
{
  // a pore anchor must see its whole ring among its local and ghost atoms
  if (!cutoff_checked && (comm->nprocs > 1 || !domain->nonperiodic)) {
    const double cut = std::min(comm->cutghost[0], comm->cutghost[1]);
    if (cut < ring_extent && comm->me == 0)
      error->warning(FLERR,
                     "Fix pore/network: ghost cutoff {:.6g} is shorter than the largest "
                     "anchor-to-ring distance {:.6g}; use comm_modify cutoff {:.6g} or "
                     "larger",
                     cut, ring_extent, ring_extent + neighbor->skin);
  }
  cutoff_checked = 1;
  if (!initialized) {
    raise_first_error(ccw_error_line, ccw_error_msg);
    // first run: channel states at the start, geometry, fluid volumes of the initial
    // pressures, forces
    geometry();
    check_update(-1);
    if (par.model == PoreFlow::MODEL_MASS) {
      solver->fill_from_pressure();
      // the reference of the balance: the fluid the non-fixed pores hold at the start
      const PoreFlow::Solver &sv = *solver;
      double vf = 0.0;
      for (int p = 0; p < sv.net.n_own; p++)
        if (sv.net.fixed_set[p] < 0) vf += sv.Vf[p];
      MPI_Allreduce(&vf, &vf_start, 1, MPI_DOUBLE, MPI_SUM, world);
    }
    store_pore_state();
    fluid_forces();
    last_update_step = update->ntimestep;
    last_update_time = current_time();
    dt_last_update = update->dt;
    initialized = 1;
  }
  if (!spring_reported) report_fluid_spring();
  stats_stale = 1;
  post_force(vflag);
  // comm_stats: the counts of this run start here (the setup's own communication is left out)
  cstats.reset();
  cs_step0 = update->ntimestep;
  cs_updates = cs_rebuilds = cs_cg = cs_passes = 0;
}

/* ----------------------------------------------------------------------
   the mechanical time step the fluid spring allows (model mass): printed once
------------------------------------------------------------------------- */

void FixPoreNetwork::report_fluid_spring()
{
  spring_reported = 1;
  stats_stale = 1;
  statistics();
  if (comm->me != 0) return;
  if (par.model != PoreFlow::MODEL_MASS)
    utils::logmesg(lmp, "Fix pore/network: model paper: the fluid adds no stiffness\n");
  else if (spring_dt > 0.0)
    utils::logmesg(lmp,
                   "Fix pore/network: fluid spring: min sqrt(m/k_fluid) = {:.4g} s over the atoms "
                   "(k_fluid = Kf |dVd/dx|^2 / Vd of the saturated pores); the mechanical step "
                   "{:.4g} s is {:.3g} of it (docs/physics-fluid.md: keep the step below about "
                   "0.3 of sqrt(m/(k_bond + k_fluid)))\n",
                   spring_dt, update->dt, update->dt / spring_dt);
}

/* ---------------------------------------------------------------------- */

bool FixPoreNetwork::predictor_active() const
{
  return use_predictor && initialized;
}

void FixPoreNetwork::post_force(int /*vflag*/)
{
  if (update->setupflag == 0 && update->ntimestep % fluid_every == 0 &&
      update->ntimestep > last_update_step)
    fluid_update();
  else if (predictor_active() && update->ntimestep > last_update_step)
    predictor_forces();

  if (!forces_flag) return;
  // the stored fluid forces, on the atoms of the group that carry one (force_atoms)
  double **f = atom->f;
  for (const int i : force_atoms) {
    f[i][0] += ffluid[i][0];
    f[i][1] += ffluid[i][1];
  }
}

/* ----------------------------------------------------------------------
   local atoms of the group with a non-zero stored fluid force: post_force() adds to them
   only (before the injected fluid spreads that is a small part of the specimen)
------------------------------------------------------------------------- */

void FixPoreNetwork::list_force_atoms()
{
  force_atoms.clear();
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++)
    if ((mask[i] & groupbit) && (ffluid[i][0] != 0.0 || ffluid[i][1] != 0.0))
      force_atoms.push_back(i);
}

/* ----------------------------------------------------------------------
   true if the owner of channel q has an intact bond to its partner (the bond contract of
   docs/bonds.md); type = its bond type, q.bond = its slot in the owner's bond list (cached:
   bond lists change only when a bond style deletes bonds)
------------------------------------------------------------------------- */

inline bool FixPoreNetwork::intact_bond(ChannelPlan &q, int &type) const
{
  const tagint tj = atom->tag[q.j];
  const int nb = atom->num_bond[q.i];
  const tagint *partners = atom->bond_atom[q.i];
  int m = q.bond;
  if (m < 0 || m >= nb || partners[m] != tj) {
    for (m = 0; m < nb && partners[m] != tj; m++) continue;
    if (m == nb) {
      q.bond = -1;
      type = 0;
      return false;
    }
    q.bond = m;
  }
  type = atom->bond_type[q.i][m];
  if (type <= 0) return false;
  if (open_types && open_types[type]) return false;
  return true;
}

/* ----------------------------------------------------------------------
   channel states (intact / broken / unbonded) and the normal forces of intact bonds, for
   the solver's apertures (Eq. 8-9)
------------------------------------------------------------------------- */

void FixPoreNetwork::update_channel_states()
{
  double **x = atom->x;
  // Normal forces of intact bonds: published by the bond style for the step of its last
  // compute() (gbm/2d: the force it applied, docs/bonds.md), else Bond::single().
  double **fnormal = nullptr;
  if (bond_force == BOND_FORCE_AUTO && force->bond) {
    int dim = -1, dim_step = -1;
    auto *fn = static_cast<double **>(force->bond->extract("fracnet_normal_force", dim));
    auto *step = static_cast<bigint *>(force->bond->extract("fracnet_normal_force_step", dim_step));
    if (fn && dim == 2 && step && dim_step == 0 && *step == update->ntimestep) fnormal = fn;
  }
  PoreFlow::Solver &sv = *solver;
  const int nchan = (int) chan_plan.size();
  for (int k = 0; k < nchan; k++) {
    ChannelPlan &q = chan_plan[k];
    // broken and unbonded are permanent: only undetermined and intact channels look at bonds
    int state = q.state, type = 0;
    if (state == UNDETERMINED)
      state = intact_bond(q, type) ? INTACT : UNBONDED;
    else if (state == INTACT && !intact_bond(q, type))
      state = BROKEN;
    if (state != q.state) {
      q.state = state;
      cslot[q.i][q.s * NCF + C_STATE] = state;    // persistent state: written at once
    }
    sv.ch_state[k] = state;
    double F = 0.0;
    if (state == INTACT) {
      if (fnormal) {
        F = fnormal[q.i][q.bond];
      } else {
        const double dx = x[q.j][0] - x[q.i][0], dy = x[q.j][1] - x[q.i][1];
        double fforce = 0.0;
        force->bond->single(type, dx * dx + dy * dy, q.i, q.j, fforce);
        F = single_returns_force ? fforce : fforce * std::sqrt(dx * dx + dy * dy);
      }
    }
    sv.ch_force[k] = F;    // > 0 compressive
  }
}

/* ----------------------------------------------------------------------
   geometry of the current configuration (the solver's Eq. 5, 8-13, 19)
------------------------------------------------------------------------- */

void FixPoreNetwork::geometry()
{
  update_channel_states();
  cstats.site = CommStats::GEOMETRY;
  solver->geometry(atom->x, atom->radius);
  epoch++;    // the slots' channel outputs are now those of the previous update
  flow_elapsed = 0.0;
}

/* ----------------------------------------------------------------------
   the owned pores' state into their slots (they migrate and go to restart files from there)
------------------------------------------------------------------------- */

void FixPoreNetwork::store_pore_state()
{
  const PoreFlow::Solver &sv = *solver;
  const int n = (int) pore_plan.size();
  for (int k = 0; k < n; k++) {
    double *p = &pslot[pore_plan[k].i][pore_plan[k].s * NPF];
    p[P_PRESS] = sv.P[k];
    p[P_VF] = sv.Vf[k];
    p[P_VD] = sv.Vd[k];
    p[P_NCRACK] = sv.ncrack[k];
    p[P_CX] = sv.cx[k];
    p[P_CY] = sv.cy[k];
  }
}

/* ----------------------------------------------------------------------
   one fluid update: advances the fluid by the mechanical time since the last one
------------------------------------------------------------------------- */

double FixPoreNetwork::current_time() const
{
  return update->atime + (double) (update->ntimestep - update->atimestep) * update->dt;
}

void FixPoreNetwork::fluid_update()
{
  // the mechanical time since the last update: steps x dt, or, when the step length changed
  // in between (fix dt/reset), the difference of the simulation times
  double elapsed = (double) (update->ntimestep - last_update_step) * update->dt;
  const double now = current_time();
  if (update->dt != dt_last_update && now > last_update_time) elapsed = now - last_update_time;
  last_update_step = update->ntimestep;
  last_update_time = now;
  dt_last_update = update->dt;
  geometry();

  // fluid time step: given, one implicit step, or a safety factor times Eq. 19 (intact
  // channels only for the limited scheme, whose limiter handles the fast crack channels:
  // dt_cm of Sec. 2.4)
  const PoreFlow::Solver &sv = *solver;
  double limit = dt_fixed;
  if (limit <= 0.0 && safety > 0.0)
    limit = safety * (par.scheme == PoreFlow::SCHEME_LIMITED ? sv.dt_cm : sv.dt_c);
  long k = 1;
  if (std::isfinite(limit) && limit > 0.0) {
    const double kk = std::ceil(elapsed / limit);
    k = kk > (double) max_substeps ? max_substeps + 1 : std::max(1L, (long) kk);
  }
  if (k > max_substeps)
    error->all(FLERR,
               "Fix pore/network: a fluid update needs more than max_substeps {} "
               "substeps of {:.4g} s: dt_c = {:.4g} s, dt_cm = {:.4g} s; use scheme "
               "implicit or limited, a larger dt, or raise max_substeps",
               max_substeps, limit, sv.dt_c, sv.dt_cm);
  check_update(-1);
  cstats.site = CommStats::SOLVE;
  last_stats = solver->advance(elapsed, k);
  if (cstats.on) {
    cs_updates++;
    cs_cg += last_stats.cg_iterations;
    cs_passes += last_stats.active_passes;
  }
  check_update(update->ntimestep);
  dt_used = last_stats.dt_used;
  flow_elapsed = elapsed;    // mean flow rates: vol / elapsed (sync_outputs)
  fluid_time += elapsed;
  store_pore_state();
  fluid_forces();
  stats_stale = 1;
}

/* ----------------------------------------------------------------------
   collective checks of a fluid update: the geometry (step < 0: after geometry()), or the
   solve of the update at step (the flags come from reductions, so every rank agrees)
------------------------------------------------------------------------- */

void FixPoreNetwork::check_update(bigint step)
{
  if (step < 0) {
    if (solver->bad_channels)
      error->all(FLERR,
                 "Fix pore/network: a channel has zero length or a non-finite bond "
                 "force (two particles at one position, or a run that blew up)");
    return;
  }
  if (last_stats.nonfinite)
    error->all(FLERR,
               "Fix pore/network: the pressure update met a non-finite pressure or "
               "fluid volume at step {} (an explicit step beyond Eq. 19's limit, or a "
               "run that blew up)",
               step);
  if (last_stats.unconverged == 0) return;
  // warn at the first unconverged solve, then at every tenfold count
  const long before = n_unconverged;
  n_unconverged += last_stats.unconverged;
  long next = 1;
  while (next <= before) next *= 10;
  if (n_unconverged >= next && comm->me == 0)
    error->warning(FLERR,
                   "Fix pore/network: {} implicit solve(s) stopped unconverged so far "
                   "(step {}: relative residual {:.3g} after {} CG iterations, "
                   "tolerance {:g}); raise max_iterations or the tolerance",
                   n_unconverged, step, last_stats.residual, last_stats.cg_iterations, par.tol);
}

/* ----------------------------------------------------------------------
   per-atom fluid force (and fluid-spring stiffness) from the current pressures
------------------------------------------------------------------------- */

void FixPoreNetwork::fluid_forces()
{
  const int nall = atom->nlocal + atom->nghost;
  if (nall) {
    memset(ffluid[0], 0, sizeof(double) * 3 * nall);
    memset(fshear[0], 0, sizeof(double) * 2 * nall);
  }
  kspring.assign(nall, 0.0);
  cstats.site = CommStats::FORCES;
  solver->forces(ffluid, fshear, kspring.data(), atom->radius);
  for (int i = 0; i < nall; i++) ffluid[i][2] = kspring[i];    // the third column
  comm_mode = COMM_FORCE;
  if (cstats.on) cstats.begin(false, 5);
  comm->reverse_comm(this, 5);
  for (int i = 0; i < atom->nlocal; i++) {    // applied: pressure + shear
    ffluid[i][0] += fshear[i][0];
    ffluid[i][1] += fshear[i][1];
  }
  // the predictor's reference: the positions of this update (ghosts too, as LAMMPS placed them)
  double **x = atom->x;
  for (int i = 0; i < nall; i++) {
    xref[i][0] = x[i][0];
    xref[i][1] = x[i][1];
  }
  list_force_atoms();
}

/* ----------------------------------------------------------------------
   between updates (model mass, every N > 1): the predictor's pressure forces at the current
   positions, plus the shear of the last update
------------------------------------------------------------------------- */

void FixPoreNetwork::predictor_forces()
{
  const int nall = atom->nlocal + atom->nghost;
  if (nall) memset(fpred[0], 0, sizeof(double) * 2 * nall);
  solver->predict_forces(atom->x, fpred);
  comm_mode = COMM_PRED;
  cstats.site = CommStats::PREDICTOR;
  if (cstats.on) cstats.begin(false, 2);
  comm->reverse_comm(this, 2);
  for (int i = 0; i < atom->nlocal; i++) {
    ffluid[i][0] = fpred[i][0] + fshear[i][0];
    ffluid[i][1] = fpred[i][1] + fshear[i][1];
  }
  list_force_atoms();
}

/* ---------------------------------------------------------------------- */

void FixPoreNetwork::statistics()
{
  // Lazy and collective: called from compute_vector() and write_restart(), which every rank
  // calls together; the volume counters accumulate locally between two calls.
  if (!stats_stale) return;
  PoreFlow::Solver &sv = *solver;
  const int nps = (int) pressure_sets.size();
  std::vector<double> &loc = stat_buf, &glob = stat_all;
  std::fill(loc.begin(), loc.end(), 0.0);
  double loc_max[2] = {-INFINITY, -INFINITY};    // pressure, -(fluid-spring time)
  const int np = sv.net.n_own;
  for (int p = 0; p < np; p++) {
    const double P = sv.P[p];
    loc_max[0] = std::max(loc_max[0], P);
    loc[0] += P;
    loc[1] += 1.0;
    loc[7] += sv.unfilled(p);
    loc[8] += sv.unsaturated(p) ? 1.0 : 0.0;
    loc[9] += sv.Vd[p];
    if (sv.net.fixed_set[p] < 0) loc[10] += sv.Vf[p];    // reservoirs are not stored fluid
  }
  for (const auto &q : chan_plan) {
    if (q.state == BROKEN) loc[2] += 1.0;
    if (q.state == UNBONDED) loc[3] += 1.0;
  }
  loc[4] = sv.loc_injected;
  loc[5] = sv.loc_stored;
  loc[6] = sv.loc_outflow;
  for (int k = 0; k < nps; k++) loc[16 + k] = sv.loc_set_outflow[k];
  cstats.site = CommStats::OUTPUT;
  MPI_Allreduce(loc.data(), glob.data(), (int) loc.size(), MPI_DOUBLE, MPI_SUM, world);
  if (cstats.on) cstats.collective((long) (loc.size() * sizeof(double)));
  // the fluid-spring time sqrt(m / k) of the local atoms
  const double *rmass = atom->rmass;
  double tmin = INFINITY;
  if (rmass)
    for (int i = 0; i < atom->nlocal; i++)
      if (ffluid[i][2] > 0.0) tmin = std::min(tmin, std::sqrt(rmass[i] / ffluid[i][2]));
  loc_max[1] = -tmin;
  double gmax[2];
  MPI_Allreduce(loc_max, gmax, 2, MPI_DOUBLE, MPI_MAX, world);
  if (cstats.on) cstats.collective((long) sizeof(loc_max));
  p_max = gmax[0];
  spring_dt = std::isfinite(gmax[1]) ? -gmax[1] : 0.0;
  p_mean = glob[1] > 0 ? glob[0] / glob[1] : 0.0;
  n_broken = (long) glob[2];
  n_unbonded = (long) glob[3];
  vol_injected += glob[4];
  vol_stored += glob[5];
  vol_outflow += glob[6];
  unfilled_total = glob[7];
  n_unsat = (long) glob[8];
  vd_total = glob[9];
  vf_total = glob[10];
  for (int k = 0; k < nps; k++) pset_inflow[k] += glob[16 + k];
  sv.loc_injected = sv.loc_stored = sv.loc_outflow = 0.0;
  std::fill(sv.loc_set_outflow.begin(), sv.loc_set_outflow.end(), 0.0);
  stats_stale = 0;
}

/* ---------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   change of the stored fluid since the start: model mass from the state, sum(Vf) now minus
   at the first setup (non-fixed pores); model paper (no fluid volume) the sum of the
   increments Vd dP / Kf.  Call after statistics().
------------------------------------------------------------------------- */

double FixPoreNetwork::stored_change() const
{
  return par.model == PoreFlow::MODEL_MASS ? vf_total - vf_start : vol_stored;
}

double FixPoreNetwork::compute_vector(int n)
{
  statistics();
  const PoreFlow::Solver &sv = *solver;
  auto finite_or_zero = [](double v) {
    return std::isfinite(v) ? v : 0.0;
  };
  switch (n) {
    case 0:
      return vol_injected;
    case 1:
      return stored_change();
    case 2:    // model mass: from the state, so that lost or created fluid shows
      return vol_injected - stored_change() - vol_outflow;
    case 3:
      return p_max;
    case 4:
      return p_mean;
    case 5:
      return (double) n_broken;
    case 6:
      return (double) n_unbonded;
    case 7:
      return dt_used;
    case 8:
      return finite_or_zero(sv.dt_c);
    case 9:
      return fluid_time;
    case 10:
      return (double) last_stats.substeps;
    case 11:
      return vol_outflow;
    case 12:
      return finite_or_zero(sv.dt_cm);
    case 13:
      return unfilled_total;
    case 14:
      return (double) n_unsat;
    case 15:
      return (double) last_stats.cg_iterations;
    case 16:
      return (double) last_stats.active_passes;
    case 17:
      return spring_dt;
    case 18:
      return vd_total;
    case 19:
      return vf_total;
    default:
      if (n - NGLOBAL < (int) pset_inflow.size()) return pset_inflow[n - NGLOBAL];
  }
  return 0.0;
}

/* ----------------------------------------------------------------------
   local output rows
------------------------------------------------------------------------- */

int FixPoreNetwork::count_local_pores() const
{
  int n = 0;
  for (int i = 0; i < atom->nlocal; i++)
    for (int s = 0; s < wp; s++)
      if (pslot[i][s * NPF + P_ID] > 0.0) n++;
  return n;
}

void FixPoreNetwork::pack_local_pores(double **array) const
{
  const bool mass = par.model == PoreFlow::MODEL_MASS;
  int row = 0;
  for (int i = 0; i < atom->nlocal; i++)
    for (int s = 0; s < wp; s++) {
      const double *p = &pslot[i][s * NPF];
      if (p[P_ID] <= 0.0) continue;
      double *r = array[row++];
      r[0] = p[P_ID];
      r[1] = p[P_CX];
      r[2] = p[P_CY];
      r[3] = p[P_PRESS];
      r[4] = p[P_VD];
      r[5] = p[P_NCRACK];
      r[6] = p[P_FIX] >= 0.0 ? 2.0 : (p[P_INJ] >= 0.0 ? 1.0 : 0.0);
      r[7] = mass ? p[P_VF] : 0.0;
      // saturation: fluid volume over the volume that fills the pore at the cavitation
      // pressure (1 = saturated)
      double sat = 1.0;
      if (mass && par.cavitation && p[P_FIX] < 0.0 && p[P_VD] > 0.0) {
        const double full = PoreFlowLaws::saturated_volume(p[P_VD], par.kf, par.p_cav);
        sat = std::min(1.0, p[P_VF] / full);
      }
      r[8] = sat;
    }
}

int FixPoreNetwork::count_local_channels() const
{
  int n = 0;
  for (int i = 0; i < atom->nlocal; i++)
    for (int s = 0; s < wc; s++)
      if (cslot[i][s * NCF + C_ID] > 0.0) n++;
  return n;
}

void FixPoreNetwork::pack_local_channels(double **array)
{
  sync_all_outputs();
  int row = 0;
  for (int i = 0; i < atom->nlocal; i++)
    for (int s = 0; s < wc; s++) {
      const double *c = &cslot[i][s * NCF];
      if (c[C_ID] <= 0.0) continue;
      double *r = array[row++];
      r[0] = c[C_ID];
      r[1] = c[C_TAGI];
      r[2] = c[C_TAGJ];
      r[3] = c[C_PL];
      r[4] = c[C_PR];
      r[5] = c[C_APER];
      r[6] = c[C_FLOW];
      r[7] = c[C_STATE];
      r[8] = c[C_LEN];
      r[9] = c[C_FORCE];
      r[10] = c[C_XM];
      r[11] = c[C_YM];
    }
}

/* ----------------------------------------------------------------------
   communication: solver vectors through the slots, or the per-atom fluid forces
------------------------------------------------------------------------- */

int FixPoreNetwork::pack_forward_comm(int n, int *list, double *buf, int pbc_flag, int *pbc)
{
  int m = 0;
  if (comm_mode == COMM_XREF) {    // reference positions, shifted as AtomVec shifts x
    double dx = 0.0, dy = 0.0;
    if (pbc_flag) {
      dx = pbc[0] * domain->xprd + (domain->triclinic ? pbc[5] * domain->xy : 0.0);
      dy = pbc[1] * domain->yprd;
    }
    for (int k = 0; k < n; k++) {
      buf[m++] = xref[list[k]][0] + dx;
      buf[m++] = xref[list[k]][1] + dy;
    }
  } else {
    for (int k = 0; k < n; k++) m = pack_comm_vectors(list[k], buf, m);
  }
  if (cstats.on) cstats.packed(buf, n, m);
  return m;
}

void FixPoreNetwork::unpack_forward_comm(int n, int first, double *buf)
{
  if (cstats.on) cstats.unpacked(buf, n);
  int m = 0;
  if (comm_mode == COMM_XREF) {
    for (int i = first; i < first + n; i++) {
      xref[i][0] = buf[m++];
      xref[i][1] = buf[m++];
    }
    return;
  }
  const int base = solver->net.n_own - atom->nlocal * wp;
  for (int i = first; i < first + n; i++)
    for (int v = 0; v < comm_nvec; v++) {
      double *vec = comm_vecs[v];
      for (int s = 0; s < wp; s++) vec[base + i * wp + s] = buf[m++];
    }
}

int FixPoreNetwork::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  if (comm_mode == COMM_FORCE) {
    for (int i = first; i < first + n; i++) {
      buf[m++] = ffluid[i][0];
      buf[m++] = ffluid[i][1];
      buf[m++] = ffluid[i][2];
      buf[m++] = fshear[i][0];
      buf[m++] = fshear[i][1];
    }
  } else if (comm_mode == COMM_PRED) {
    for (int i = first; i < first + n; i++) {
      buf[m++] = fpred[i][0];
      buf[m++] = fpred[i][1];
    }
  } else {
    for (int i = first; i < first + n; i++) m = pack_comm_vectors(i, buf, m);
  }
  if (cstats.on) cstats.packed(buf, n, m);
  return m;
}

// the wp slots of atom i of every vector being exchanged (0 for an unused slot)
int FixPoreNetwork::pack_comm_vectors(int i, double *buf, int m) const
{
  for (int v = 0; v < comm_nvec; v++) {
    const double *vec = comm_vecs[v];
    for (int s = 0; s < wp; s++) {
      const int idx = slot_index(i, s);
      buf[m++] = idx >= 0 ? vec[idx] : 0.0;
    }
  }
  return m;
}

void FixPoreNetwork::unpack_reverse_comm(int n, int *list, double *buf)
{
  if (cstats.on) cstats.unpacked(buf, n);
  int m = 0;
  if (comm_mode == COMM_FORCE) {
    for (int k = 0; k < n; k++) {
      const int i = list[k];
      ffluid[i][0] += buf[m++];
      ffluid[i][1] += buf[m++];
      ffluid[i][2] += buf[m++];
      fshear[i][0] += buf[m++];
      fshear[i][1] += buf[m++];
    }
    return;
  }
  if (comm_mode == COMM_PRED) {
    for (int k = 0; k < n; k++) {
      const int i = list[k];
      fpred[i][0] += buf[m++];
      fpred[i][1] += buf[m++];
    }
    return;
  }
  for (int k = 0; k < n; k++) {
    const int i = list[k];
    for (int v = 0; v < comm_nvec; v++) {
      double *vec = comm_vecs[v];
      for (int s = 0; s < wp; s++) {
        const int idx = slot_index(i, s);
        const double val = buf[m++];
        if (idx >= 0) vec[idx] += val;
      }
    }
  }
}

/* ----------------------------------------------------------------------
   per-atom arrays
------------------------------------------------------------------------- */

void FixPoreNetwork::grow_arrays(int nmax)
{
  memory->grow(pslot, nmax, wp * NPF, "pore/network:pslot");
  memory->grow(ringtag, nmax, wr, "pore/network:ringtag");
  memory->grow(cslot, nmax, wc * NCF, "pore/network:cslot");
  memory->grow(ffluid, nmax, 3, "pore/network:ffluid");
  memory->grow(fshear, nmax, 2, "pore/network:fshear");
  memory->grow(xref, nmax, 2, "pore/network:xref");
  memory->grow(fpred, nmax, 2, "pore/network:fpred");
  memory->grow(out_epoch, nmax, "pore/network:out_epoch");
  memory->grow(first_chan, nmax, "pore/network:first_chan");
  memory->grow(nchan_at, nmax, "pore/network:nchan_at");
  for (int i = nmax_alloc; i < nmax; i++) {    // scratch rows: keep them defined
    out_epoch[i] = epoch;
    first_chan[i] = nchan_at[i] = 0;
    ffluid[i][0] = ffluid[i][1] = ffluid[i][2] = 0.0;
    fshear[i][0] = fshear[i][1] = xref[i][0] = xref[i][1] = fpred[i][0] = fpred[i][1] = 0.0;
  }
  array_atom = ffluid;
  nmax_alloc = nmax;
}

void FixPoreNetwork::copy_arrays(int i, int j, int /*delflag*/)
{
  sync_outputs(i);
  out_epoch[j] = epoch;
  memcpy(pslot[j], pslot[i], sizeof(double) * wp * NPF);
  memcpy(ringtag[j], ringtag[i], sizeof(double) * wr);
  memcpy(cslot[j], cslot[i], sizeof(double) * wc * NCF);
  for (int c = 0; c < 3; c++) ffluid[j][c] = ffluid[i][c];
  for (int c = 0; c < 2; c++) {
    fshear[j][c] = fshear[i][c];
    xref[j][c] = xref[i][c];
  }
}

void FixPoreNetwork::set_arrays(int i)
{
  for (int k = 0; k < wp * NPF; k++) pslot[i][k] = 0.0;
  for (int s = 0; s < wp; s++) pslot[i][s * NPF + P_INJ] = pslot[i][s * NPF + P_FIX] = -1.0;
  for (int k = 0; k < wr; k++) ringtag[i][k] = 0.0;
  for (int k = 0; k < wc * NCF; k++) cslot[i][k] = 0.0;
  ffluid[i][0] = ffluid[i][1] = ffluid[i][2] = 0.0;
  fshear[i][0] = fshear[i][1] = 0.0;
  xref[i][0] = atom->x[i][0];
  xref[i][1] = atom->x[i][1];
  out_epoch[i] = epoch;
}

int FixPoreNetwork::pack_exchange(int i, double *buf)
{
  const int m = pack_slots(i, buf);
  if (cstats.on) cstats.migrate(m);    // an atom leaving this rank (CommBrick::exchange)
  return m;
}

int FixPoreNetwork::pack_slots(int i, double *buf)
{
  sync_outputs(i);
  int m = 0;
  for (int k = 0; k < wp * NPF; k++) buf[m++] = pslot[i][k];
  for (int k = 0; k < wr; k++) buf[m++] = ringtag[i][k];
  for (int k = 0; k < wc * NCF; k++) buf[m++] = cslot[i][k];
  for (int c = 0; c < 3; c++) buf[m++] = ffluid[i][c];
  for (int c = 0; c < 2; c++) buf[m++] = fshear[i][c];
  for (int c = 0; c < 2; c++) buf[m++] = xref[i][c];
  return m;
}

int FixPoreNetwork::unpack_exchange(int nlocal, double *buf)
{
  out_epoch[nlocal] = epoch;
  int m = 0;
  for (int k = 0; k < wp * NPF; k++) pslot[nlocal][k] = buf[m++];
  for (int k = 0; k < wr; k++) ringtag[nlocal][k] = buf[m++];
  for (int k = 0; k < wc * NCF; k++) cslot[nlocal][k] = buf[m++];
  for (int c = 0; c < 3; c++) ffluid[nlocal][c] = buf[m++];
  for (int c = 0; c < 2; c++) fshear[nlocal][c] = buf[m++];
  for (int c = 0; c < 2; c++) xref[nlocal][c] = buf[m++];
  return m;
}

/* ----------------------------------------------------------------------
   per-atom restart: [size, version, wp, wr, wc, pore slots, ring tags, channel slots, force]
------------------------------------------------------------------------- */

int FixPoreNetwork::pack_restart(int i, double *buf)
{
  sync_outputs(i);
  int m = 1;
  buf[m++] = RESTART_VERSION;
  buf[m++] = wp;
  buf[m++] = wr;
  buf[m++] = wc;
  m += pack_slots(i, &buf[m]);
  buf[0] = m;
  return m;
}

void FixPoreNetwork::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  const int row = atom->nextra_store;
  int m = 0;
  // the blocks of the fixes before this one: trust no count of a damaged file
  for (int k = 0; k < nth; k++) {
    const double c = extra[nlocal][m];
    if (!(c >= 1 && c <= row - m))
      error->one(FLERR,
                 "Fix pore/network: per-atom restart data of atom {} damaged (block {} "
                 "has size {})",
                 atom->tag[nlocal], k, c);
    m += static_cast<int>(c);
  }
  if (m >= row || !(extra[nlocal][m] >= 2 && extra[nlocal][m] <= row - m))
    error->one(FLERR, "Fix pore/network: per-atom restart data of atom {} damaged",
               atom->tag[nlocal]);
  const int size = static_cast<int>(extra[nlocal][m]);
  const double *buf = &extra[nlocal][m];
  if (size < 2 || (int) buf[1] != RESTART_VERSION)
    error->one(FLERR,
               "Fix pore/network: the restart data of atom {} have version {}, this fix "
               "reads version {} (written by another fracnet version?)",
               atom->tag[nlocal], size < 2 ? -1 : (int) buf[1], RESTART_VERSION);
  if (size != maxsize_restart() || (int) buf[2] != wp || (int) buf[3] != wr || (int) buf[4] != wc)
    error->one(FLERR,
               "Fix pore/network: the restart data of atom {} do not match network file "
               "{} (different network?)",
               atom->tag[nlocal], network_file);
  buf += 5;
  for (int k = 0; k < size - 5; k++)
    if (!std::isfinite(buf[k]))
      error->one(FLERR,
                 "Fix pore/network: per-atom restart data of atom {} hold a non-finite "
                 "value (damaged restart file?)",
                 atom->tag[nlocal]);
  out_epoch[nlocal] = epoch;
  // topology and set membership come from the file and the current keywords; the fluid
  // state (pressures, fluid volumes, areas, channel states, forces) from the restart file
  for (int s = 0; s < wp; s++) {
    double *p = &pslot[nlocal][s * NPF];
    const double *q = &buf[s * NPF];
    if (q[P_ID] != p[P_ID])
      error->one(FLERR,
                 "Fix pore/network: atom {} anchors pore {} in the restart file but pore "
                 "{} in network file {}",
                 atom->tag[nlocal], (long) q[P_ID], (long) p[P_ID], network_file);
    if (p[P_ID] <= 0.0) continue;
    for (int f : {P_PRESS, P_VF, P_VD, P_NCRACK, P_CX, P_CY}) p[f] = q[f];
    if (p[P_FIX] >= 0.0) {    // a changed `pressure` value takes effect
      p[P_PRESS] = pressure_sets[(int) p[P_FIX]].value;
      p[P_VF] = PoreFlowLaws::saturated_volume(p[P_VD], par.kf, p[P_PRESS]);
    }
  }
  buf += wp * NPF + wr;
  for (int s = 0; s < wc; s++) {
    double *c = &cslot[nlocal][s * NCF];
    const double *q = &buf[s * NCF];
    if (q[C_ID] != c[C_ID])
      error->one(FLERR,
                 "Fix pore/network: atom {} holds channel {} in the restart file but "
                 "channel {} in network file {}",
                 atom->tag[nlocal], (long) q[C_ID], (long) c[C_ID], network_file);
    for (int f = C_STATE; f < NCF; f++) c[f] = q[f];
  }
  buf += wc * NCF;
  for (int c = 0; c < 3; c++) ffluid[nlocal][c] = buf[c];
  for (int c = 0; c < 2; c++) fshear[nlocal][c] = buf[3 + c];
  for (int c = 0; c < 2; c++) xref[nlocal][c] = buf[5 + c];
}

int FixPoreNetwork::size_restart(int /*nlocal*/)
{
  return maxsize_restart();
}

int FixPoreNetwork::maxsize_restart()
{
  return 5 + wp * NPF + wr + wc * NCF + 7;
}

/* ----------------------------------------------------------------------
   global restart: counters and clocks
------------------------------------------------------------------------- */

void FixPoreNetwork::write_restart(FILE *fp)
{
  sync_all_outputs();    // before the per-atom data are packed
  statistics();          // fold the local volume counters into the global ones
  std::vector<double> list = {RESTART_MAGIC,
                              0.0,    // the count of values, set below
                              (double) RESTART_VERSION,
                              (double) npores_total,
                              (double) nchannels_total,
                              (double) initialized,
                              (double) last_update_step,
                              fluid_time,
                              vol_injected,
                              vol_stored,
                              vol_outflow,
                              dt_used,
                              (double) par.model,
                              (double) pset_inflow.size(),
                              last_update_time,
                              dt_last_update,
                              vf_start,
                              std::isfinite(solver->dt_c) ? solver->dt_c : 0.0,
                              std::isfinite(solver->dt_cm) ? solver->dt_cm : 0.0,
                              (double) last_stats.substeps,
                              (double) last_stats.cg_iterations,
                              (double) last_stats.active_passes,
                              (double) n_unconverged};
  list.insert(list.end(), pset_inflow.begin(), pset_inflow.end());
  list[1] = (double) list.size();
  if (comm->me == 0) {
    // (layout: magic, count, RESTART_FIXED - 2 fixed entries, then the per-set inflows)
    int size = (int) (list.size() * sizeof(double));
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list.data(), sizeof(double), list.size(), fp);
  }
}

void FixPoreNetwork::restart(char *buf)
{
  const auto *all = reinterpret_cast<const double *>(buf);
  if (all[0] != RESTART_MAGIC)
    error->all(FLERR,
               "Fix pore/network: the restart file holds no fix pore/network data of "
               "this format (written by another fracnet version, or damaged)");
  const double count = all[1];
  if (!(count >= RESTART_FIXED && count <= RESTART_FIXED + 1e6 && count == std::floor(count)))
    error->all(FLERR,
               "Fix pore/network: restart data count {} out of range (damaged restart "
               "file?)",
               count);
  const double *list = all + 2;    // from here the layout of fracnet 0.2 with version 3
  if ((int) list[0] != RESTART_VERSION)
    error->all(FLERR,
               "Fix pore/network: restart data version {}, this fix reads version {} "
               "(written by another fracnet version?)",
               (int) list[0], RESTART_VERSION);
  // a damaged file: refuse values no run writes
  for (int k = 1; k < (int) count - 2; k++)
    if (!std::isfinite(list[k]))
      error->all(FLERR,
                 "Fix pore/network: restart data entry {} is not a finite number "
                 "(damaged restart file?)",
                 k);
  if ((long) list[1] != npores_total || (long) list[2] != nchannels_total)
    error->all(FLERR,
               "Fix pore/network: the restart file has {} pores and {} channels, network "
               "file {} has {} and {}",
               (long) list[1], (long) list[2], network_file, npores_total, nchannels_total);
  if ((int) list[10] != par.model)
    error->all(FLERR,
               "Fix pore/network: the restart file was written with model {}, the fix "
               "has model {}",
               (int) list[10] == PoreFlow::MODEL_MASS ? "mass" : "paper",
               par.model == PoreFlow::MODEL_MASS ? "mass" : "paper");
  bool counts_ok = true;
  for (int k = 17; k <= 20; k++) counts_ok = counts_ok && list[k] >= 0.0;
  if ((list[3] != 0.0 && list[3] != 1.0) || list[4] < 0 || list[5] < 0 || list[11] < 0 ||
      list[11] != std::floor(list[11]) || RESTART_FIXED + list[11] != count || !counts_ok)
    error->all(FLERR,
               "Fix pore/network: restart data out of range (initialized {}, step {}, "
               "fluid time {}, pressure sets {}, {} values; damaged restart file?)",
               list[3], list[4], list[5], list[11], count);
  initialized = (int) list[3];
  last_update_step = (bigint) list[4];
  fluid_time = list[5];
  vol_injected = list[6];
  vol_stored = list[7];
  vol_outflow = list[8];
  dt_used = list[9];
  last_update_time = list[12];
  dt_last_update = list[13];
  vf_start = list[14];
  solver->dt_c = list[15];    // the thermo entries of the last update, until the next one
  solver->dt_cm = list[16];
  last_stats.substeps = (long) list[17];
  last_stats.cg_iterations = (long) list[18];
  last_stats.active_passes = (long) list[19];
  n_unconverged = (long) list[20];
  const int nps = (int) list[11];
  // the per-set outflows continue set by set: the sets must stay those of the first run
  if (nps != (int) pset_inflow.size())
    error->all(FLERR,
               "Fix pore/network: the restart file has {} pressure set(s), the fix has "
               "{}: keep the pressure sets of the run that wrote it (their outflows "
               "and the fluid balance continue)",
               nps, pset_inflow.size());
  for (int k = 0; k < nps; k++) pset_inflow[k] = list[21 + k];
}

/* ---------------------------------------------------------------------- */

double FixPoreNetwork::memory_usage()
{
  double bytes = (double) nmax_alloc * (wp * NPF + wr + wc * NCF + 9) * sizeof(double);
  bytes += (double) nmax_alloc * 3 * sizeof(int);
  bytes += (double) chan_plan.capacity() * sizeof(ChannelPlan);
  bytes += (double) pore_plan.capacity() * sizeof(PorePlan);
  bytes += (double) (own_index.capacity() + force_atoms.capacity()) * sizeof(int);
  const PoreFlow::Solver &sv = *solver;
  bytes += (double) (sv.net.ring_atom.capacity() + 8 * sv.net.ch_i.capacity()) * sizeof(int);
  bytes += (double) (16 * sv.P.capacity() + 14 * sv.ch_aper.capacity() +
                     4 * sv.net.ring_atom.capacity()) *
      sizeof(double);
  return bytes;
}
