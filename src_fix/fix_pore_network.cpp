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
#include "neighbor.h"
#include "update.h"

#include "pore_flow_laws.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <unordered_map>
#include <unordered_set>

using namespace LAMMPS_NS;
using namespace FixConst;
namespace PFL = PoreFlowLaws;

namespace {

constexpr const char *MAGIC = "fracnet_pore_network";
constexpr int FORMAT_VERSION = 1;
constexpr size_t CHUNK = 1 << 16;    // int64 values per broadcast while reading the file
constexpr int RESTART_VERSION = 1;
constexpr long NO_ERROR = std::numeric_limits<long>::max();

bool parse_int64(const std::string &word, int64_t &value)
{
  if (word.empty()) return false;
  errno = 0;
  char *end = nullptr;
  const long long v = strtoll(word.c_str(), &end, 10);
  if (errno != 0 || end == word.c_str() || *end != '\0') return false;
  value = v;
  return true;
}

bool valid_set_name(const std::string &s)
{
  if (s.empty() || !(isalpha((unsigned char) s[0]) || s[0] == '_')) return false;
  for (char c : s)
    if (!(isalnum((unsigned char) c) || c == '_')) return false;
  return true;
}

std::string joined(const std::vector<std::string> &words)
{
  std::string s;
  for (size_t k = 0; k < words.size(); k++) s += (k ? " " : "") + words[k];
  return s;
}

// Line reader of the network file (rank 0 only): data lines with comments stripped.
class NetworkReader {
 public:
  explicit NetworkReader(const std::string &path) : path(path) { fp = fopen(path.c_str(), "r"); }
  ~NetworkReader()
  {
    if (fp) fclose(fp);
  }
  bool ok() const { return fp != nullptr; }

  // next non-blank line after comment removal; false at end of file
  bool next(std::vector<std::string> &words)
  {
    std::string line;
    while (read_line(line)) {
      lineno++;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      words.clear();
      size_t k = 0;
      while (k < line.size()) {
        while (k < line.size() && isspace((unsigned char) line[k])) k++;
        size_t e = k;
        while (e < line.size() && !isspace((unsigned char) line[e])) e++;
        if (e > k) words.emplace_back(line.substr(k, e - k));
        k = e;
      }
      if (!words.empty()) {
        last_data = lineno;
        return true;
      }
    }
    return false;
  }

  std::string path;
  int lineno = 0, last_data = 0;

 private:
  FILE *fp;
  bool read_line(std::string &line)
  {
    line.clear();
    char buf[4096];
    while (fgets(buf, sizeof(buf), fp)) {
      line += buf;
      if (!line.empty() && line.back() == '\n') return true;
    }
    return !line.empty();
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

/* ---------------------------------------------------------------------- */

FixPoreNetwork::FixPoreNetwork(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), pslot(nullptr), ringtag(nullptr), cslot(nullptr), ffluid(nullptr),
    pacc(nullptr), ring_idx(nullptr), chan_idx(nullptr), nmax_alloc(0), comm_mode(COMM_FULL),
    open_types(nullptr), single_returns_force(0), callbacks(0)
{
  // system requirements (issue 2): 2D bonded disks in SI units
  if (!atom->style_match("bpm/sphere"))
    error->all(FLERR, "Fix pore/network requires atom_style bpm/sphere (2D bonded disks)");
  if (domain->dimension != 2)
    error->all(FLERR, "Fix pore/network requires dimension 2, got dimension {}",
               domain->dimension);
  if (strcmp(update->unit_style, "si") != 0)
    error->all(FLERR, "Fix pore/network requires units si, got units {}", update->unit_style);
  if (force->newton_bond)
    error->all(FLERR, "Fix pore/network requires newton_bond off (use 'newton on off'): both "
                      "atoms of a bond must store it");
  if (!atom->tag_enable || atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "Fix pore/network requires atom IDs and an atom map");

  parse_args(narg, arg);

  vector_flag = 1;
  size_vector = 13 + (int) pressure_sets.size();
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 2;
  peratom_freq = 1;
  restart_global = 1;
  restart_peratom = 1;
  stores_ids = 1;
  // the fluid clock keeps the step of its last update: refuse reset_timestep
  time_depend = 1;

  initialized = 0;
  last_update_step = update->ntimestep;
  fluid_time = vol_injected = vol_stored = vol_outflow = 0.0;
  dt_used = dt_c = dt_cm = 0.0;
  nsub_last = 0;
  pset_inflow.assign(pressure_sets.size(), 0.0);
  loc_pset.assign(pressure_sets.size(), 0.0);
  vdsum.assign(inject_sets.size(), 0.0);
  vdsum_all.assign(inject_sets.size(), 0.0);
  stat_buf.assign(7 + pressure_sets.size(), 0.0);
  stat_all.assign(7 + pressure_sets.size(), 0.0);
  p_max = p_mean = 0.0;
  n_broken = n_unbonded = 0;
  loc_injected = loc_stored = loc_outflow = 0.0;
  cutoff_checked = 0;
  stats_stale = 1;
  dt_reduced = 1;
  dt_local[0] = dt_local[1] = INFINITY;

  read_network();

  if (volume_change && fluid_every > 1 && comm->me == 0)
    error->warning(FLERR, "Fix pore/network: volume_change yes with every {} lags the fluid "
                          "stiffness Kf dVd/Vd behind the particles and can be unstable; "
                          "use every 1 (docs/physics-fluid.md)", fluid_every);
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
  memory->destroy(pacc);
  memory->destroy(ring_idx);
  memory->destroy(chan_idx);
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

  // defaults: Table 2 of the paper
  mu = 1.0e-3;
  kf = 6.5e9;
  a0 = 5.0e-7;
  f0 = 1.0e4;
  ac0 = 1.25e-4;
  lambda = 0.2;
  mexp = 1.2;
  p0 = 0.0;
  fluid_every = 1;
  dt_fixed = 0.0;
  safety = 0.5;
  scheme = LIMITED;
  alpha = 0.5;
  volume_change = 0;
  forces_flag = 1;
  vd_floor = 1.0e-3;
  max_substeps = 1000000;

  auto number = [&](int iarg, const char *kw) {
    if (iarg >= narg) arg_error(fmt::format("keyword {} is missing a value", kw));
    if (!utils::is_double(arg[iarg]))
      arg_error(fmt::format("keyword {} expects a number, got '{}'", kw, arg[iarg]));
    return atof(arg[iarg]);
  };
  auto positive = [&](int iarg, const char *kw, const char *what) {
    const double v = number(iarg, kw);
    if (!(v > 0.0)) arg_error(fmt::format("{} must be > 0, got {} {}", what, kw, arg[iarg]));
    return v;
  };
  auto yesno = [&](int iarg, const char *kw) {
    if (iarg >= narg) arg_error(fmt::format("keyword {} is missing a value", kw));
    if (strcmp(arg[iarg], "yes") == 0) return 1;
    if (strcmp(arg[iarg], "no") == 0) return 0;
    arg_error(fmt::format("keyword {} expects yes or no, got '{}'", kw, arg[iarg]));
  };
  auto setname = [&](int iarg, const char *kw) {
    if (iarg >= narg) arg_error(fmt::format("keyword {} is missing a set name", kw));
    if (!valid_set_name(arg[iarg]))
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
    if (kw == "viscosity") {
      mu = positive(iarg + 1, "viscosity", "viscosity");
      iarg += 2;
    } else if (kw == "bulk") {
      kf = positive(iarg + 1, "bulk", "fluid bulk modulus");
      iarg += 2;
    } else if (kw == "aperture") {
      a0 = positive(iarg + 1, "aperture", "initial aperture a0");
      f0 = positive(iarg + 2, "aperture", "reference force F0");
      iarg += 3;
    } else if (kw == "crack") {
      ac0 = positive(iarg + 1, "crack", "crack aperture ac0");
      lambda = number(iarg + 2, "crack");
      if (lambda < 0.0)
        arg_error(fmt::format("crack multiplier lambda must be >= 0, got {}", lambda));
      iarg += 3;
    } else if (kw == "expansion") {
      mexp = positive(iarg + 1, "expansion", "expansion constant m");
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
      const double v = number(iarg + 1, "every");
      if (v < 1 || v != std::floor(v) || v > 1e9)
        arg_error(fmt::format("every must be a positive integer, got {}", arg[iarg + 1]));
      fluid_every = (int) v;
      iarg += 2;
    } else if (kw == "dt") {
      if (iarg + 1 < narg && strcmp(arg[iarg + 1], "auto") == 0) {
        dt_fixed = 0.0;
        safety = positive(iarg + 2, "dt auto", "dt auto safety factor");
        iarg += 3;
      } else {
        dt_fixed = positive(iarg + 1, "dt", "fluid time step");
        iarg += 2;
      }
    } else if (kw == "scheme") {
      if (iarg + 1 >= narg) arg_error("keyword scheme is missing a value");
      if (strcmp(arg[iarg + 1], "explicit") == 0) {
        scheme = EXPLICIT;
        iarg += 2;
      } else if (strcmp(arg[iarg + 1], "limited") == 0) {
        scheme = LIMITED;
        alpha = number(iarg + 2, "scheme limited");
        if (!(alpha > 0.0 && alpha <= 1.0))
          arg_error(fmt::format("scheme limited: safety factor alpha must be in (0, 1], got {}",
                                arg[iarg + 2]));
        iarg += 3;
      } else {
        arg_error(fmt::format("scheme must be explicit or limited, got '{}'", arg[iarg + 1]));
      }
    } else if (kw == "inject") {
      const std::string name = setname(iarg + 1, "inject");
      check_unique(name);
      inject_sets.push_back({name, number(iarg + 2, "inject"), -1});
      iarg += 3;
    } else if (kw == "pressure") {
      const std::string name = setname(iarg + 1, "pressure");
      check_unique(name);
      pressure_sets.push_back({name, number(iarg + 2, "pressure"), -1});
      iarg += 3;
    } else if (kw == "volume_change") {
      volume_change = yesno(iarg + 1, "volume_change");
      iarg += 2;
    } else if (kw == "forces") {
      forces_flag = yesno(iarg + 1, "forces");
      iarg += 2;
    } else if (kw == "vd_floor") {
      vd_floor = positive(iarg + 1, "vd_floor", "pore area floor fraction");
      iarg += 2;
    } else if (kw == "max_substeps") {
      const double v = positive(iarg + 1, "max_substeps", "max_substeps");
      max_substeps = (long) v;
      iarg += 2;
    } else {
      arg_error(fmt::format("unknown keyword '{}'", kw));
    }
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
  if (first.value == NO_ERROR) return;
  std::string text = msg;
  int len = (int) text.size();
  MPI_Bcast(&len, 1, MPI_INT, first.rank, world);
  text.resize(len);
  MPI_Bcast(&text[0], len, MPI_CHAR, first.rank, world);
  error->all(FLERR, "Fix pore/network: {}", text);
}

/* ----------------------------------------------------------------------
   read the network file (docs/network-format.md, same rules as format.py):
   rank 0 reads and broadcasts chunks; every rank keeps what is anchored on
   its own atoms (pores: lowest ring ID; channels: lower ID of the pair)
------------------------------------------------------------------------- */

void FixPoreNetwork::read_network()
{
  const int me = comm->me;
  const int nlocal = atom->nlocal;
  std::unique_ptr<NetworkReader> rd;
  long eline = NO_ERROR;    // rank 0's first parse error
  std::string emsg;
  auto fail = [&](int line, const std::string &m) {
    if (eline == NO_ERROR) {
      eline = line;
      emsg = fmt::format("{}:{}: {}", network_file, line, m);
    }
  };
  std::vector<std::string> words;
  auto local_index = [&](int64_t tag) -> int {
    if (tag < 1 || tag > atom->map_tag_max) return -1;
    const int i = atom->map((tagint) tag);
    return (i >= 0 && i < nlocal) ? i : -1;
  };

  // ---- header
  int64_t header[3] = {0, 0, 0};
  if (me == 0) {
    rd = std::make_unique<NetworkReader>(network_file);
    if (!rd->ok()) {
      eline = 0;
      emsg = fmt::format("cannot open network file {}: {}", network_file, strerror(errno));
    } else if (!rd->next(words)) {
      fail(rd->last_data, "unexpected end of file, expected the magic line");
    } else {
      int64_t version;
      if (words[0] != MAGIC || words.size() != 2)
        fail(rd->lineno, fmt::format("first data line must be '{} {}', got '{}'", MAGIC,
                                     FORMAT_VERSION, joined(words)));
      else if (!parse_int64(words[1], version))
        fail(rd->lineno, fmt::format("format version must be an integer, got '{}'", words[1]));
      else if (version != FORMAT_VERSION)
        fail(rd->lineno, fmt::format("unsupported format version {} (this reader knows {})",
                                     version, FORMAT_VERSION));
      std::unordered_map<std::string, int64_t> seen;
      while (eline == NO_ERROR) {
        if (!rd->next(words)) {
          fail(rd->last_data, "unexpected end of file, expected the 'Pores' section");
          break;
        }
        const std::string &key = words[0];
        if (key == "Pores") break;
        if (key == "meta") {
          if (words.size() < 2) fail(rd->lineno, "meta needs a key");
          continue;
        }
        if (key != "units" && key != "pores" && key != "channels" && key != "sets") {
          fail(rd->lineno, fmt::format("unknown header keyword '{}'", key));
        } else if (seen.count(key)) {
          fail(rd->lineno, fmt::format("header keyword '{}' given twice", key));
        } else if (words.size() != 2) {
          fail(rd->lineno, fmt::format("header keyword '{}' takes one value", key));
        } else if (key == "units") {
          if (words[1] != "si")
            fail(rd->lineno, fmt::format("units must be 'si', got '{}'", words[1]));
          seen[key] = 0;
        } else {
          int64_t v;
          if (!parse_int64(words[1], v))
            fail(rd->lineno, fmt::format("{} count must be an integer, got '{}'", key, words[1]));
          else if (v < 0)
            fail(rd->lineno, fmt::format("{} count must be >= 0, got {}", key, v));
          seen[key] = v;
        }
      }
      if (eline == NO_ERROR) {
        for (const char *key : {"units", "pores", "channels", "sets"})
          if (!seen.count(key)) {
            fail(rd->lineno, fmt::format("header keyword '{}' missing before 'Pores'", key));
            break;
          }
      }
      if (eline == NO_ERROR && seen["pores"] < 1) fail(rd->lineno, "pores count must be positive");
      if (eline == NO_ERROR) {
        header[0] = seen["pores"];
        header[1] = seen["channels"];
        header[2] = seen["sets"];
      }
    }
  }
  raise_first_error(eline, emsg);
  MPI_Bcast(header, 3, MPI_INT64_T, 0, world);
  npores_total = header[0];
  nchannels_total = header[1];
  const int64_t nsets = header[2];

  std::vector<PoreRecord> pores;
  std::unordered_map<int64_t, int> pore_lookup;
  std::vector<int> npore_at(nlocal, 0), nring_at(nlocal, 0), nchan_at(nlocal, 0);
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
  int64_t next_pore = 1;    // rank 0: next pore to read
  int64_t done = 0;
  while (done < npores_total) {
    buf.clear();
    if (me == 0 && eline == NO_ERROR) {
      while (next_pore <= npores_total && buf.size() < CHUNK) {
        if (!rd->next(words)) {
          fail(rd->last_data, fmt::format("unexpected end of file, expected pore {}", next_pore));
          break;
        }
        std::vector<int64_t> v(words.size());
        bool ok = true;
        for (size_t k = 0; k < words.size() && ok; k++)
          if (!parse_int64(words[k], v[k])) {
            fail(rd->lineno, fmt::format("pore entry must be an integer, got '{}'", words[k]));
            ok = false;
          }
        if (!ok) break;
        if (v[0] != next_pore) {
          fail(rd->lineno, fmt::format("expected pore id {}, got {}", next_pore, v[0]));
          break;
        }
        if (v.size() < 2 || v[1] < 3 || (int64_t) v.size() != 2 + v[1]) {
          fail(rd->lineno,
               fmt::format("pore {}: expected 'id n' and n >= 3 atom IDs", next_pore));
          break;
        }
        const int64_t n = v[1];
        for (int64_t k = 0; k < n && ok; k++) {
          if (v[2 + k] < 1) {
            fail(rd->lineno, fmt::format("pore {}: atom IDs must be positive, got {}", next_pore,
                                         v[2 + k]));
            ok = false;
          } else if (v[2 + k] == v[2 + (k + 1) % n]) {
            fail(rd->lineno,
                 fmt::format("pore {} repeats atom {} in a row", next_pore, v[2 + k]));
            ok = false;
          }
        }
        if (!ok) break;
        buf.push_back(rd->lineno);
        buf.insert(buf.end(), v.begin(), v.end());
        next_pore++;
      }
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
      double twice_area = 0.0;
      for (int m = 0; m < n; m++) {
        const int q = (m + 1) % n;
        twice_area += rx[m] * ry[q] - rx[q] * ry[m];
        for (int r = m + 1; r < n; r++)
          extent = std::max(extent, std::hypot(rx[r] - rx[m], ry[r] - ry[m]));
      }
      if (!(twice_area > 0.0)) {
        cline = line;
        cmsg = fmt::format("{}:{}: pore {}: the ring is not a counter-clockwise walk (signed "
                           "polygon area {:.6g} m^2 at the current positions)",
                           network_file, line, pid, 0.5 * twice_area);
        break;
      }
      const int64_t anchor = *std::min_element(ring, ring + n);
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

  // ---- channels: records [line, id, i, j, left, right]
  if (me == 0 && eline == NO_ERROR) {
    if (!rd->next(words))
      fail(rd->last_data, "unexpected end of file, expected the 'Channels' section");
    else if (words.size() != 1 || words[0] != "Channels")
      fail(rd->lineno, fmt::format("expected 'Channels' after {} pores, got '{}'", npores_total,
                                   joined(words)));
  }
  raise_first_error(eline, emsg);

  std::vector<ChannelRecord> channels;
  std::unordered_set<uint64_t> pairs;
  int64_t next_channel = 1;
  done = 0;
  while (done < nchannels_total) {
    buf.clear();
    if (me == 0 && eline == NO_ERROR) {
      while (next_channel <= nchannels_total && buf.size() < CHUNK) {
        if (!rd->next(words)) {
          fail(rd->last_data,
               fmt::format("unexpected end of file, expected channel {}", next_channel));
          break;
        }
        if (words.size() != 5) {
          fail(rd->lineno, fmt::format("channel {}: expected 5 values, got {}", next_channel,
                                       words.size()));
          break;
        }
        int64_t v[5];
        bool ok = true;
        for (int k = 0; k < 5 && ok; k++)
          if (!parse_int64(words[k], v[k])) {
            fail(rd->lineno, fmt::format("channel entry must be an integer, got '{}'", words[k]));
            ok = false;
          }
        if (!ok) break;
        const int64_t c = next_channel;
        if (v[0] != c)
          fail(rd->lineno, fmt::format("expected channel id {}, got {}", c, v[0]));
        else if (v[1] < 1 || v[2] < 1)
          fail(rd->lineno, fmt::format("channel {}: atom IDs must be positive", c));
        else if (v[1] == v[2])
          fail(rd->lineno, fmt::format("channel {} joins atom {} to itself", c, v[1]));
        else if (v[3] < 0 || v[3] > npores_total || v[4] < 0 || v[4] > npores_total)
          fail(rd->lineno,
               fmt::format("channel {} names a missing pore ({}, {})", c, v[3], v[4]));
        else if (v[3] == v[4])
          fail(rd->lineno, fmt::format("channel {} has pore {} on both sides", c, v[3]));
        if (eline != NO_ERROR) break;
        buf.push_back(rd->lineno);
        buf.insert(buf.end(), v, v + 5);
        next_channel++;
      }
    }
    broadcast(buf);

    // the owner of each pore resolves its anchor and slot and checks the ring step
    const size_t nrec = buf.size() / 6;
    std::vector<int64_t> mine(6 * nrec, 0), all(6 * nrec, 0);
    for (size_t r = 0; r < nrec; r++) {
      const int64_t *v = &buf[6 * r + 1];
      for (int side = 0; side < 2; side++) {
        const int64_t pid = v[3 + side];
        if (pid == 0) continue;
        auto it = pore_lookup.find(pid);
        if (it == pore_lookup.end()) continue;
        const PoreRecord &p = pores[it->second];
        const int64_t a = side == 0 ? v[1] : v[2], b = side == 0 ? v[2] : v[1];
        bool step = false;
        const size_t n = p.ring.size();
        for (size_t m = 0; m < n && !step; m++) step = p.ring[m] == a && p.ring[(m + 1) % n] == b;
        mine[6 * r + 3 * side] = *std::min_element(p.ring.begin(), p.ring.end());
        mine[6 * r + 3 * side + 1] = p.slot;
        mine[6 * r + 3 * side + 2] = step ? 1 : 2;
      }
    }
    if (nrec) MPI_Allreduce(mine.data(), all.data(), 6 * nrec, MPI_INT64_T, MPI_SUM, world);

    long cline = NO_ERROR;
    std::string cmsg;
    for (size_t r = 0; r < nrec && cline == NO_ERROR; r++) {
      const int line = (int) buf[6 * r];
      const int64_t *v = &buf[6 * r + 1];
      for (int side = 0; side < 2; side++) {
        if (v[3 + side] == 0 || all[6 * r + 3 * side + 2] == 1) continue;
        const int64_t a = side == 0 ? v[1] : v[2], b = side == 0 ? v[2] : v[1];
        cline = line;
        cmsg = fmt::format("{}:{}: channel {}: step {}->{} is not in the ring of its {} pore {}",
                           network_file, line, v[0], a, b, side == 0 ? "left" : "right",
                           v[3 + side]);
        break;
      }
      if (cline != NO_ERROR) break;
      const int64_t lo = std::min(v[1], v[2]), hi = std::max(v[1], v[2]);
      const int i = local_index(lo);
      if (i >= 0) {
        const uint64_t key = ((uint64_t) lo << 32) | (uint64_t) hi;
        if (!pairs.insert(key).second) {
          cline = line;
          cmsg = fmt::format("{}:{}: channel {}: atom pair ({}, {}) appears more than once",
                             network_file, line, v[0], lo, hi);
          break;
        }
        ChannelRecord rec{v[0], v[1], v[2], v[3], v[4], all[6 * r], all[6 * r + 1],
                          all[6 * r + 3], all[6 * r + 4], i, nchan_at[i]++};
        channels.push_back(rec);
      }
      done++;
    }
    // local errors (duplicates) differ between ranks: the lowest line wins
    raise_first_error(std::min(cline, eline), cline <= eline ? cmsg : emsg);
  }
  pairs.clear();

  // ---- sets
  if (me == 0 && eline == NO_ERROR) {
    if (!rd->next(words))
      fail(rd->last_data, "unexpected end of file, expected the 'Sets' section");
    else if (words.size() != 1 || words[0] != "Sets")
      fail(rd->lineno, fmt::format("expected 'Sets' after {} channels, got '{}'",
                                   nchannels_total, joined(words)));
  }
  raise_first_error(eline, emsg);

  std::unordered_set<std::string> set_names;
  std::vector<std::string> file_sets;
  std::vector<int64_t> pending;    // rank 0: IDs of the current line not yet sent
  int pending_line = 0;
  for (int64_t s = 0; s < nsets; s++) {
    // set header: [line, count, name...]
    buf.clear();
    if (me == 0 && eline == NO_ERROR) {
      if (!rd->next(words)) {
        fail(rd->last_data, "unexpected end of file, expected a set");
      } else if (words.size() != 2) {
        fail(rd->lineno, "a set starts with 'name count'");
      } else if (!valid_set_name(words[0])) {
        fail(rd->lineno, fmt::format("invalid set name '{}'", words[0]));
      } else if (set_names.count(words[0])) {
        fail(rd->lineno, fmt::format("set '{}' given twice", words[0]));
      } else {
        int64_t count;
        if (!parse_int64(words[1], count))
          fail(rd->lineno, fmt::format("count of set {} must be an integer, got '{}'", words[0],
                                       words[1]));
        else if (count < 0)
          fail(rd->lineno, fmt::format("set {}: count must be >= 0, got {}", words[0], count));
        else {
          set_names.insert(words[0]);
          buf.push_back(rd->lineno);
          buf.push_back(count);
          for (char ch : words[0]) buf.push_back(ch);
        }
      }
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

    // IDs in chunks: [line, id] pairs
    int64_t sent = 0;
    while (sent < count) {
      buf.clear();
      if (me == 0 && eline == NO_ERROR) {
        while (sent + (int64_t) (buf.size() / 2) < count && buf.size() < CHUNK) {
          if (pending.empty()) {
            if (!rd->next(words)) {
              fail(rd->last_data, fmt::format("unexpected end of file, expected pore IDs of set {}",
                                              name));
              break;
            }
            pending_line = rd->lineno;
            for (const auto &w : words) {
              int64_t v;
              if (!parse_int64(w, v)) {
                fail(rd->lineno,
                     fmt::format("pore ID of set {} must be an integer, got '{}'", name, w));
                break;
              }
              if (v < 1 || v > npores_total) {
                fail(rd->lineno, fmt::format("set {} names a missing pore {}", name, v));
                break;
              }
              pending.push_back(v);
            }
            if (eline != NO_ERROR) break;
            const int64_t have = sent + (int64_t) (buf.size() / 2) + (int64_t) pending.size();
            if (have > count) {
              fail(rd->lineno,
                   fmt::format("set {}: {} IDs given, count says {}", name, have, count));
              break;
            }
          }
          // this line's IDs go out together
          for (int64_t v : pending) {
            buf.push_back(pending_line);
            buf.push_back(v);
          }
          pending.clear();
        }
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
            cmsg = fmt::format("{}:{}: set {} repeats a pore ({})", network_file, buf[k], name,
                               p.id);
          }
          continue;
        }
        p.mark = (int) s;
        if (inj >= 0 || pfix >= 0) {
          if (p.inj >= 0 || p.pfix >= 0) {
            const std::string other =
                p.inj >= 0 ? inject_sets[p.inj].name : pressure_sets[p.pfix].name;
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
    }
  }
  if (me == 0 && eline == NO_ERROR && rd->next(words))
    fail(rd->lineno, fmt::format("unexpected data after the last set: '{}'", joined(words)));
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
    wl[2] = std::max(wl[2], nchan_at[i]);
  }
  MPI_Allreduce(wl, wg, 3, MPI_INT, MPI_MAX, world);
  wp = wg[0];
  wr = wg[1];
  wc = wg[2];
  comm_forward = 3 * wp;
  comm_reverse = std::max(3 * wp, 2);
  maxexchange = wp * NPF + wr + wc * NCF + 2;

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
    for (size_t k = 0; k < p.ring.size(); k++)
      ringtag[p.local][p.ringoff + k] = (double) p.ring[k];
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
  open_types = nullptr;
  single_returns_force = 0;
  if (force->bond) {
    int dim = 0;
    open_types = static_cast<int *>(force->bond->extract("fracnet_open_types", dim));
    if (open_types && dim != 1)
      error->all(FLERR, "Fix pore/network: bond style {} returns fracnet_open_types with dim {} "
                        "(expected 1)", force->bond_style, dim);
    // bpm/rotational returns the force itself from single() (checked against compute
    // bond/local on LAMMPS 22Jul2025), not force/r as the LAMMPS convention, bpm/spring and
    // the fracnet bond contract have it.
    single_returns_force = utils::strmatch(force->bond_style, "^bpm/rotational") ? 1 : 0;
  } else if (atom->nbonds > 0) {
    error->all(FLERR, "Fix pore/network: the system has bonds but no bond style: the apertures "
                      "of intact bonds (Eq. 8-9) need the bond force");
  }
}

/* ----------------------------------------------------------------------
   reneighboring: owned slots and cached local indices (closest images)
------------------------------------------------------------------------- */

void FixPoreNetwork::setup_pre_neighbor()
{
  build_lists();
}

void FixPoreNetwork::pre_neighbor()
{
  build_lists();
}

void FixPoreNetwork::build_lists()
{
  const int nlocal = atom->nlocal;
  // a lost atom would look like a ring atom out of ghost range: say what happened instead
  bigint nme = nlocal, nall = 0;
  MPI_Allreduce(&nme, &nall, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (nall != atom->natoms)
    error->all(FLERR, "Fix pore/network: {} atoms were lost (unstable dynamics, or atoms left "
                      "a non-periodic box): the pore network needs every ring atom",
               atom->natoms - nall);
  const tagint *tag = atom->tag;
  pore_i.clear();
  pore_s.clear();
  chan_i.clear();
  chan_s.clear();

  auto find = [&](int i, double t, const char *what, double id) {
    const tagint tg = (tagint) t;
    int j = (tg >= 1 && tg <= atom->map_tag_max) ? atom->map(tg) : -1;
    if (j < 0)
      error->one(FLERR,
                 "Fix pore/network: atom {} of {} {} (stored on atom {}) is neither local nor a "
                 "ghost on rank {}: the ghost cutoff is too short for this network; use "
                 "'comm_modify cutoff {:.6g}' or larger (largest pore extent {:.6g} m at load)",
                 tg, what, (long) id, tag[i], comm->me, ring_extent + neighbor->skin,
                 ring_extent);
    return domain->closest_image(i, j);
  };

  for (int i = 0; i < nlocal; i++) {
    for (int s = 0; s < wp; s++) {
      const double *p = &pslot[i][s * NPF];
      if (p[P_ID] <= 0.0) continue;
      pore_i.push_back(i);
      pore_s.push_back(s);
      const int off = (int) p[P_RINGOFF], n = (int) p[P_RINGLEN];
      for (int k = 0; k < n; k++)
        ring_idx[i][off + k] = find(i, ringtag[i][off + k], "pore", p[P_ID]);
    }
    for (int s = 0; s < wc; s++) {
      const double *c = &cslot[i][s * NCF];
      if (c[C_ID] <= 0.0) continue;
      chan_i.push_back(i);
      chan_s.push_back(s);
      const double partner = ((tagint) c[C_TAGI] == tag[i]) ? c[C_TAGJ] : c[C_TAGI];
      chan_idx[i][3 * s] = find(i, partner, "channel", c[C_ID]);
      chan_idx[i][3 * s + 1] = c[C_PL] > 0 ? find(i, c[C_ANCL], "channel", c[C_ID]) : -1;
      chan_idx[i][3 * s + 2] = c[C_PR] > 0 ? find(i, c[C_ANCR], "channel", c[C_ID]) : -1;
    }
  }
}

/* ---------------------------------------------------------------------- */

void FixPoreNetwork::setup(int vflag)
{
  // a pore anchor must see its whole ring among its local and ghost atoms
  if (!cutoff_checked && (comm->nprocs > 1 || !domain->nonperiodic)) {
    const double cut = std::min(comm->cutghost[0], comm->cutghost[1]);
    if (cut < ring_extent && comm->me == 0)
      error->warning(FLERR, "Fix pore/network: ghost cutoff {:.6g} is shorter than the largest "
                            "pore extent {:.6g}; use comm_modify cutoff {:.6g} or larger",
                     cut, ring_extent, ring_extent + neighbor->skin);
  }
  cutoff_checked = 1;
  if (!initialized) {
    // first run: channel states at the start, geometry and forces of the initial pressures
    geometry();
    for (size_t k = 0; k < pore_i.size(); k++) {
      double *p = &pslot[pore_i[k]][pore_s[k] * NPF];
      p[P_VDPREV] = p[P_VD];
    }
    fluid_forces();
    last_update_step = update->ntimestep;
    initialized = 1;
  }
  stats_stale = 1;
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

void FixPoreNetwork::post_force(int /*vflag*/)
{
  if (update->setupflag == 0 && update->ntimestep % fluid_every == 0 &&
      update->ntimestep > last_update_step)
    fluid_update();

  if (!forces_flag) return;
  double **f = atom->f;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & groupbit) {
      f[i][0] += ffluid[i][0];
      f[i][1] += ffluid[i][1];
    }
}

/* ----------------------------------------------------------------------
   true if local atom i has an intact bond to local/ghost atom j (bond contract of TEAM.md)
------------------------------------------------------------------------- */

bool FixPoreNetwork::intact_bond(int i, int j, int &type) const
{
  const tagint tj = atom->tag[j];
  const int nb = atom->num_bond[i];
  for (int m = 0; m < nb; m++)
    if (atom->bond_atom[i][m] == tj) {
      type = atom->bond_type[i][m];
      if (type <= 0) return false;
      if (open_types && open_types[type]) return false;
      return true;
    }
  type = 0;
  return false;
}

void FixPoreNetwork::zero_pacc(int ncol)
{
  const int nall = atom->nlocal + atom->nghost;
  for (int i = 0; i < nall; i++)
    for (int s = 0; s < wp; s++)
      for (int c = 0; c < ncol; c++) pacc[i][3 * s + c] = 0.0;
}

/* ----------------------------------------------------------------------
   geometry of the current configuration: channel states, apertures (Eq. 8-11),
   conductances (Eq. 5), pore areas (Eq. 13), critical time steps (Eq. 19)
------------------------------------------------------------------------- */

void FixPoreNetwork::geometry()
{
  double **x = atom->x;
  const double *radius = atom->radius;
  const tagint *tag = atom->tag;

  // accumulators per pore slot: broken channels, sum of conductances, same for intact ones
  zero_pacc(3);
  for (size_t k = 0; k < chan_i.size(); k++) {
    const int i = chan_i[k], s = chan_s[k];
    double *c = &cslot[i][s * NCF];
    const int j = chan_idx[i][3 * s];
    // file orientation: pore_left lies on the left of atom_i -> atom_j
    const bool anchor_is_i = (tagint) c[C_TAGI] == tag[i];
    const int ii = anchor_is_i ? i : j, jj = anchor_is_i ? j : i;
    const double dx = x[jj][0] - x[ii][0], dy = x[jj][1] - x[ii][1];
    const double d = std::sqrt(dx * dx + dy * dy);

    int type = 0;
    const bool intact = intact_bond(i, j, type);
    int state = (int) c[C_STATE];
    if (state == UNDETERMINED) state = intact ? INTACT : UNBONDED;
    else if (state == INTACT && !intact) state = BROKEN;    // permanent

    double F = 0.0, a;
    if (state == INTACT) {
      double fforce = 0.0;
      force->bond->single(type, d * d, i, j, fforce);
      F = single_returns_force ? fforce : fforce * d;    // > 0 compressive
      a = PFL::aperture_intact(F, a0, f0);               // Eq. 8-9
    } else {
      const double w = PFL::surface_gap(d, radius[ii], radius[jj]);    // Eq. 11
      a = PFL::aperture_open(w, ac0, lambda);                            // Eq. 10
    }
    const bool sealed = c[C_PL] <= 0.0 || c[C_PR] <= 0.0;    // channels to the outside
    const double cond = sealed ? 0.0 : PFL::conductance(a, mu, d);
    c[C_STATE] = state;
    c[C_FLOW] = 0.0;
    c[C_APER] = a;
    c[C_LEN] = d;
    c[C_FORCE] = F;
    c[C_COND] = cond;
    c[C_XM] = 0.5 * (x[ii][0] + x[jj][0]);
    c[C_YM] = 0.5 * (x[ii][1] + x[jj][1]);

    for (int side = 0; side < 2; side++) {
      const int anc = chan_idx[i][3 * s + 1 + side];
      if (anc < 0) continue;
      double *acc = &pacc[anc][3 * (int) c[side == 0 ? C_SLOTL : C_SLOTR]];
      if (state == BROKEN) acc[0] += 1.0;
      acc[1] += cond;
      if (state == INTACT) acc[2] += cond;
    }
  }
  comm_mode = COMM_ACC3;
  comm->reverse_comm(this, 3 * wp);

  double dtmin[2] = {INFINITY, INFINITY};
  std::fill(vdsum.begin(), vdsum.end(), 0.0);
  for (size_t k = 0; k < pore_i.size(); k++) {
    const int i = pore_i[k], s = pore_s[k];
    double *p = &pslot[i][s * NPF];
    const int off = (int) p[P_RINGOFF], n = (int) p[P_RINGLEN];
    const int *idx = &ring_idx[i][off];
    double cx = 0.0, cy = 0.0, rmin = INFINITY;
    for (int m = 0; m < n; m++) {
      cx += x[idx[m]][0];
      cy += x[idx[m]][1];
      rmin = std::min(rmin, radius[idx[m]]);
    }
    const double area = PFL::pore_area(n, [&](int m, double &xm, double &ym, double &rm) {
      xm = x[idx[m]][0];
      ym = x[idx[m]][1];
      rm = radius[idx[m]];
    });
    const double *acc = &pacc[i][3 * s];
    const int ncrack = (int) std::lround(acc[0]);
    // Eq. 13, floored so that a crushed pore never reaches zero or negative area
    const double vd = std::max(area * PFL::expansion_factor(mexp, ncrack), vd_floor * rmin * rmin);
    p[P_VD] = vd;
    p[P_NCRACK] = ncrack;
    p[P_CX] = cx / n;
    p[P_CY] = cy / n;
    if (p[P_FIX] < 0.0) {
      if (acc[1] > 0.0) dtmin[0] = std::min(dtmin[0], PFL::critical_dt_pore(vd, kf, acc[1]));
      if (acc[2] > 0.0) dtmin[1] = std::min(dtmin[1], PFL::critical_dt_pore(vd, kf, acc[2]));
    }
    if (p[P_INJ] >= 0.0) vdsum[(int) p[P_INJ]] += vd;
  }
  dt_local[0] = dtmin[0];
  dt_local[1] = dtmin[1];
  dt_reduced = 0;
  if (dt_fixed <= 0.0) {    // dt auto: the substep count needs the global minima now
    double dtg[2];
    MPI_Allreduce(dtmin, dtg, 2, MPI_DOUBLE, MPI_MIN, world);
    dt_c = dtg[0];
    dt_cm = dtg[1];
    dt_reduced = 1;
  }
  if (!vdsum.empty()) {
    MPI_Allreduce(vdsum.data(), vdsum_all.data(), (int) vdsum.size(), MPI_DOUBLE, MPI_SUM, world);
    std::copy(vdsum_all.begin(), vdsum_all.end(), vdsum.begin());
  }
}

/* ----------------------------------------------------------------------
   one fluid update: advances the fluid by the mechanical time since the last one
------------------------------------------------------------------------- */

void FixPoreNetwork::fluid_update()
{
  const double elapsed = (double) (update->ntimestep - last_update_step) * update->dt;
  last_update_step = update->ntimestep;
  geometry();

  // fluid time step: given, or a safety factor times Eq. 19 (intact channels only for the
  // limited scheme, whose limiter handles the fast crack channels: dt_cm of Sec. 2.4)
  double limit = dt_fixed;
  if (limit <= 0.0) limit = safety * (scheme == LIMITED ? dt_cm : dt_c);
  long k = 1;
  if (std::isfinite(limit) && limit > 0.0) k = std::max(1L, (long) std::ceil(elapsed / limit));
  if (k > max_substeps)
    error->all(FLERR, "Fix pore/network: a fluid update needs {} substeps of {:.4g} s (more than "
                      "max_substeps {}): dt_c = {:.4g} s, dt_cm = {:.4g} s; use scheme limited, a "
                      "larger dt, or raise max_substeps", k, limit, max_substeps,
               dt_reduced ? dt_c : dt_local[0], dt_reduced ? dt_cm : dt_local[1]);
  const double dts = elapsed / (double) k;
  nsub_last = k;
  dt_used = dts;

  comm_mode = COMM_FULL;    // P, Vd and the fixed flag for the limiter
  comm->forward_comm(this, 3 * wp);
  for (long sub = 0; sub < k; sub++) {
    if (sub > 0) {
      comm_mode = COMM_PRESS;
      comm->forward_comm(this, wp);
    }
    substep(dts, sub == k - 1 ? elapsed : 0.0, (int) k);
  }
  fluid_time += elapsed;
  fluid_forces();
  stats_stale = 1;
}

/* ----------------------------------------------------------------------
   one explicit fluid substep: Eq. 5 per channel (limited by Eq. 24), Eq. 12 per pore
------------------------------------------------------------------------- */

void FixPoreNetwork::substep(double dts, double last, int nsub)
{
  // last > 0 on the last substep of an update: the fluid time of the whole update
  zero_pacc(1);
  for (size_t m = 0; m < chan_i.size(); m++) {
    const int i = chan_i[m], s = chan_s[m];
    double *c = &cslot[i][s * NCF];
    if (c[C_COND] <= 0.0) continue;
    const int al = chan_idx[i][3 * s + 1], ar = chan_idx[i][3 * s + 2];
    const double *pl = &pslot[al][(int) c[C_SLOTL] * NPF];
    const double *pr = &pslot[ar][(int) c[C_SLOTR] * NPF];
    const double dP = pl[P_PRESS] - pr[P_PRESS];
    double dV = c[C_COND] * dP * dts;    // Eq. 5: volume moved left -> right
    if (scheme == LIMITED) {
      const double vl = pl[P_FIX] >= 0.0 ? INFINITY : pl[P_VD];
      const double vr = pr[P_FIX] >= 0.0 ? INFINITY : pr[P_VD];
      dV = PFL::limited_volume_increment(
          dV, PFL::ultimate_volume_increment(alpha, vl, vr, pl[P_PRESS], pr[P_PRESS], kf));
    }
    c[C_FLOW] += dV;
    if (last > 0.0) c[C_FLOW] /= last;    // mean flow rate over the update
    pacc[al][3 * (int) c[C_SLOTL]] -= dV;
    pacc[ar][3 * (int) c[C_SLOTR]] += dV;
  }
  comm_mode = COMM_ACC1;
  comm->reverse_comm(this, wp);

  for (size_t m = 0; m < pore_i.size(); m++) {
    const int i = pore_i[m], s = pore_s[m];
    double *p = &pslot[i][s * NPF];
    double dV = pacc[i][3 * s];
    if (p[P_FIX] >= 0.0) {    // fixed pressure: the exchanged volume leaves the network
      loc_outflow += dV;
      loc_pset[(int) p[P_FIX]] += dV;
      if (last > 0.0) p[P_VDPREV] = p[P_VD];
      continue;
    }
    const double vd = p[P_VD];
    if (p[P_INJ] >= 0.0) {    // injection split over the set in proportion to Vd
      const int set = (int) p[P_INJ];
      const double vin = inject_sets[set].value * vd / vdsum[set] * dts;
      dV += vin;
      loc_injected += vin;
    }
    if (volume_change) {    // mechanical volume change, spread over the substeps
      const double dvd = (p[P_VD] - p[P_VDPREV]) / nsub;
      dV -= dvd;
      loc_stored += dvd;
    }
    const double dP = PFL::pressure_increment(kf, dV, vd);    // Eq. 12
    p[P_PRESS] += dP;
    loc_stored += vd * dP / kf;
    if (last > 0.0) p[P_VDPREV] = p[P_VD];
  }
}

/* ----------------------------------------------------------------------
   per-atom fluid force from the current pressures: pressure on the pore-side arcs of
   every ring particle, viscous shear f_s = a dP / 2 on both particles of a channel
------------------------------------------------------------------------- */

void FixPoreNetwork::fluid_forces()
{
  comm_mode = COMM_PRESS;
  comm->forward_comm(this, wp);

  double **x = atom->x;
  const double *radius = atom->radius;
  const tagint *tag = atom->tag;
  const int nall = atom->nlocal + atom->nghost;
  for (int i = 0; i < nall; i++) ffluid[i][0] = ffluid[i][1] = 0.0;

  for (size_t k = 0; k < pore_i.size(); k++) {
    const int i = pore_i[k], s = pore_s[k];
    const double *p = &pslot[i][s * NPF];
    const double P = p[P_PRESS];
    if (P == 0.0) continue;
    const int off = (int) p[P_RINGOFF], n = (int) p[P_RINGLEN];
    const int *idx = &ring_idx[i][off];
    for (int m = 0; m < n; m++) {
      const int a = idx[m], nx = idx[(m + 1) % n], pv = idx[(m + n - 1) % n];
      double fx, fy;
      PFL::arc_pressure_force(P, radius[a], x[nx][0] - x[a][0], x[nx][1] - x[a][1],
                              x[pv][0] - x[a][0], x[pv][1] - x[a][1], fx, fy);
      ffluid[a][0] += fx;
      ffluid[a][1] += fy;
    }
  }

  for (size_t k = 0; k < chan_i.size(); k++) {
    const int i = chan_i[k], s = chan_s[k];
    const double *c = &cslot[i][s * NCF];
    if (c[C_COND] <= 0.0) continue;
    const int j = chan_idx[i][3 * s];
    const double *pl = &pslot[chan_idx[i][3 * s + 1]][(int) c[C_SLOTL] * NPF];
    const double *pr = &pslot[chan_idx[i][3 * s + 2]][(int) c[C_SLOTR] * NPF];
    const bool anchor_is_i = (tagint) c[C_TAGI] == tag[i];
    const int ii = anchor_is_i ? i : j, jj = anchor_is_i ? j : i;
    const double dx = x[jj][0] - x[ii][0], dy = x[jj][1] - x[ii][1];
    const double d = std::sqrt(dx * dx + dy * dy);
    // unit normal from the left pore to the right pore: i -> j turned clockwise
    double fx, fy;
    PFL::viscous_shear_force(c[C_APER], pl[P_PRESS] - pr[P_PRESS], dy / d, -dx / d, fx, fy);
    ffluid[i][0] += fx;
    ffluid[i][1] += fy;
    ffluid[j][0] += fx;
    ffluid[j][1] += fy;
  }
  comm_mode = COMM_FORCE;
  comm->reverse_comm(this, 2);
}

/* ---------------------------------------------------------------------- */

void FixPoreNetwork::statistics()
{
  // Lazy and collective: called from compute_vector() and write_restart(), which every rank
  // calls together; the volume counters accumulate locally between two calls.
  if (!stats_stale) return;
  double loc_max[3] = {-INFINITY, -INFINITY, -INFINITY};
  double loc[7] = {0, 0, 0, 0, 0, 0, 0};
  for (size_t k = 0; k < pore_i.size(); k++) {
    const double P = pslot[pore_i[k]][pore_s[k] * NPF + P_PRESS];
    loc_max[0] = std::max(loc_max[0], P);
    loc[0] += P;
    loc[1] += 1.0;
  }
  for (size_t k = 0; k < chan_i.size(); k++) {
    const int state = (int) cslot[chan_i[k]][chan_s[k] * NCF + C_STATE];
    if (state == BROKEN) loc[2] += 1.0;
    if (state == UNBONDED) loc[3] += 1.0;
  }
  loc[4] = loc_injected;
  loc[5] = loc_stored;
  loc[6] = loc_outflow;
  const int nps = (int) loc_pset.size();
  std::vector<double> &sums = stat_buf, &glob = stat_all;
  std::copy(loc, loc + 7, sums.begin());
  std::copy(loc_pset.begin(), loc_pset.end(), sums.begin() + 7);
  MPI_Allreduce(sums.data(), glob.data(), 7 + nps, MPI_DOUBLE, MPI_SUM, world);
  // maxima: pressure, and the critical steps (negated minima) if not reduced yet
  loc_max[1] = -dt_local[0];
  loc_max[2] = -dt_local[1];
  double gmax[3];
  MPI_Allreduce(loc_max, gmax, 3, MPI_DOUBLE, MPI_MAX, world);
  p_max = gmax[0];
  if (!dt_reduced) {
    dt_c = -gmax[1];
    dt_cm = -gmax[2];
    dt_reduced = 1;
  }
  p_mean = glob[1] > 0 ? glob[0] / glob[1] : 0.0;
  n_broken = (long) glob[2];
  n_unbonded = (long) glob[3];
  vol_injected += glob[4];
  vol_stored += glob[5];
  vol_outflow += glob[6];
  for (int k = 0; k < nps; k++) pset_inflow[k] += glob[7 + k];
  loc_injected = loc_stored = loc_outflow = 0.0;
  std::fill(loc_pset.begin(), loc_pset.end(), 0.0);
  stats_stale = 0;
}

/* ---------------------------------------------------------------------- */

double FixPoreNetwork::compute_vector(int n)
{
  statistics();
  auto finite_or_zero = [](double v) { return std::isfinite(v) ? v : 0.0; };
  switch (n) {
    case 0:
      return vol_injected;
    case 1:
      return vol_stored;
    case 2:
      return vol_injected - vol_stored - vol_outflow;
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
      return finite_or_zero(dt_c);
    case 9:
      return fluid_time;
    case 10:
      return (double) nsub_last;
    case 11:
      return vol_outflow;
    case 12:
      return finite_or_zero(dt_cm);
    default:
      if (n - 13 < (int) pset_inflow.size()) return pset_inflow[n - 13];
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

void FixPoreNetwork::pack_local_channels(double **array) const
{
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
   communication
------------------------------------------------------------------------- */

int FixPoreNetwork::pack_forward_comm(int n, int *list, double *buf, int /*pbc_flag*/,
                                      int * /*pbc*/)
{
  int m = 0;
  for (int k = 0; k < n; k++) {
    const double *p = pslot[list[k]];
    for (int s = 0; s < wp; s++) {
      buf[m++] = p[s * NPF + P_PRESS];
      if (comm_mode == COMM_FULL) {
        buf[m++] = p[s * NPF + P_VD];
        buf[m++] = p[s * NPF + P_FIX];
      }
    }
  }
  return m;
}

void FixPoreNetwork::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    double *p = pslot[i];
    for (int s = 0; s < wp; s++) {
      p[s * NPF + P_PRESS] = buf[m++];
      if (comm_mode == COMM_FULL) {
        p[s * NPF + P_VD] = buf[m++];
        p[s * NPF + P_FIX] = buf[m++];
      }
    }
  }
}

int FixPoreNetwork::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    if (comm_mode == COMM_FORCE) {
      buf[m++] = ffluid[i][0];
      buf[m++] = ffluid[i][1];
    } else {
      const int ncol = comm_mode == COMM_ACC3 ? 3 : 1;
      for (int s = 0; s < wp; s++)
        for (int c = 0; c < ncol; c++) buf[m++] = pacc[i][3 * s + c];
    }
  }
  return m;
}

void FixPoreNetwork::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int i = list[k];
    if (comm_mode == COMM_FORCE) {
      ffluid[i][0] += buf[m++];
      ffluid[i][1] += buf[m++];
    } else {
      const int ncol = comm_mode == COMM_ACC3 ? 3 : 1;
      for (int s = 0; s < wp; s++)
        for (int c = 0; c < ncol; c++) pacc[i][3 * s + c] += buf[m++];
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
  memory->grow(ffluid, nmax, 2, "pore/network:ffluid");
  memory->grow(pacc, nmax, 3 * wp, "pore/network:pacc");
  memory->grow(ring_idx, nmax, wr, "pore/network:ring_idx");
  memory->grow(chan_idx, nmax, 3 * wc, "pore/network:chan_idx");
  array_atom = ffluid;
  nmax_alloc = nmax;
}

void FixPoreNetwork::copy_arrays(int i, int j, int /*delflag*/)
{
  memcpy(pslot[j], pslot[i], sizeof(double) * wp * NPF);
  memcpy(ringtag[j], ringtag[i], sizeof(double) * wr);
  memcpy(cslot[j], cslot[i], sizeof(double) * wc * NCF);
  ffluid[j][0] = ffluid[i][0];
  ffluid[j][1] = ffluid[i][1];
}

void FixPoreNetwork::set_arrays(int i)
{
  for (int k = 0; k < wp * NPF; k++) pslot[i][k] = 0.0;
  for (int s = 0; s < wp; s++) pslot[i][s * NPF + P_INJ] = pslot[i][s * NPF + P_FIX] = -1.0;
  for (int k = 0; k < wr; k++) ringtag[i][k] = 0.0;
  for (int k = 0; k < wc * NCF; k++) cslot[i][k] = 0.0;
  ffluid[i][0] = ffluid[i][1] = 0.0;
}

int FixPoreNetwork::pack_exchange(int i, double *buf)
{
  int m = 0;
  for (int k = 0; k < wp * NPF; k++) buf[m++] = pslot[i][k];
  for (int k = 0; k < wr; k++) buf[m++] = ringtag[i][k];
  for (int k = 0; k < wc * NCF; k++) buf[m++] = cslot[i][k];
  buf[m++] = ffluid[i][0];
  buf[m++] = ffluid[i][1];
  return m;
}

int FixPoreNetwork::unpack_exchange(int nlocal, double *buf)
{
  int m = 0;
  for (int k = 0; k < wp * NPF; k++) pslot[nlocal][k] = buf[m++];
  for (int k = 0; k < wr; k++) ringtag[nlocal][k] = buf[m++];
  for (int k = 0; k < wc * NCF; k++) cslot[nlocal][k] = buf[m++];
  ffluid[nlocal][0] = buf[m++];
  ffluid[nlocal][1] = buf[m++];
  return m;
}

/* ----------------------------------------------------------------------
   per-atom restart: [size, wp, wr, wc, pore slots, ring tags, channel slots, force]
------------------------------------------------------------------------- */

int FixPoreNetwork::pack_restart(int i, double *buf)
{
  int m = 1;
  buf[m++] = wp;
  buf[m++] = wr;
  buf[m++] = wc;
  m += pack_exchange(i, &buf[m]);
  buf[0] = m;
  return m;
}

void FixPoreNetwork::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  const int size = static_cast<int>(extra[nlocal][m]);
  const double *buf = &extra[nlocal][m];
  if (size != maxsize_restart() || (int) buf[1] != wp || (int) buf[2] != wr || (int) buf[3] != wc)
    error->one(FLERR, "Fix pore/network: the restart data of atom {} do not match network file "
                      "{} (different network?)", atom->tag[nlocal], network_file);
  buf += 4;
  // topology and set membership come from the file and the current keywords; the fluid
  // state (pressures, areas, channel states, forces) from the restart file
  for (int s = 0; s < wp; s++) {
    double *p = &pslot[nlocal][s * NPF];
    const double *q = &buf[s * NPF];
    if (q[P_ID] != p[P_ID])
      error->one(FLERR, "Fix pore/network: atom {} anchors pore {} in the restart file but pore "
                        "{} in network file {}", atom->tag[nlocal], (long) q[P_ID],
                 (long) p[P_ID], network_file);
    if (p[P_ID] <= 0.0) continue;
    for (int f : {P_PRESS, P_VD, P_VDPREV, P_NCRACK, P_CX, P_CY}) p[f] = q[f];
    if (p[P_FIX] >= 0.0) p[P_PRESS] = pressure_sets[(int) p[P_FIX]].value;
  }
  buf += wp * NPF + wr;
  for (int s = 0; s < wc; s++) {
    double *c = &cslot[nlocal][s * NCF];
    const double *q = &buf[s * NCF];
    if (q[C_ID] != c[C_ID])
      error->one(FLERR, "Fix pore/network: atom {} holds channel {} in the restart file but "
                        "channel {} in network file {}", atom->tag[nlocal], (long) q[C_ID],
                 (long) c[C_ID], network_file);
    for (int f = C_STATE; f < NCF; f++) c[f] = q[f];
  }
  buf += wc * NCF;
  ffluid[nlocal][0] = buf[0];
  ffluid[nlocal][1] = buf[1];
}

int FixPoreNetwork::size_restart(int /*nlocal*/)
{
  return maxsize_restart();
}

int FixPoreNetwork::maxsize_restart()
{
  return 4 + wp * NPF + wr + wc * NCF + 2;
}

/* ----------------------------------------------------------------------
   global restart: counters and clocks
------------------------------------------------------------------------- */

void FixPoreNetwork::write_restart(FILE *fp)
{
  statistics();    // fold the local volume counters into the global ones
  std::vector<double> list = {(double) RESTART_VERSION,
                              (double) npores_total,
                              (double) nchannels_total,
                              (double) initialized,
                              (double) last_update_step,
                              fluid_time,
                              vol_injected,
                              vol_stored,
                              vol_outflow,
                              dt_used,
                              dt_c,
                              dt_cm,
                              (double) nsub_last,
                              (double) pset_inflow.size()};
  list.insert(list.end(), pset_inflow.begin(), pset_inflow.end());
  if (comm->me == 0) {
    int size = (int) (list.size() * sizeof(double));
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list.data(), sizeof(double), list.size(), fp);
  }
}

void FixPoreNetwork::restart(char *buf)
{
  const auto *list = reinterpret_cast<const double *>(buf);
  if ((int) list[0] != RESTART_VERSION)
    error->all(FLERR, "Fix pore/network: unknown restart data version {}", (int) list[0]);
  if ((long) list[1] != npores_total || (long) list[2] != nchannels_total)
    error->all(FLERR, "Fix pore/network: the restart file has {} pores and {} channels, network "
                      "file {} has {} and {}", (long) list[1], (long) list[2], network_file,
               npores_total, nchannels_total);
  initialized = (int) list[3];
  last_update_step = (bigint) list[4];
  fluid_time = list[5];
  vol_injected = list[6];
  vol_stored = list[7];
  vol_outflow = list[8];
  dt_used = list[9];
  dt_c = list[10];
  dt_cm = list[11];
  nsub_last = (long) list[12];
  const int nps = (int) list[13];
  for (int k = 0; k < nps && k < (int) pset_inflow.size(); k++) pset_inflow[k] = list[14 + k];
}

/* ---------------------------------------------------------------------- */

double FixPoreNetwork::memory_usage()
{
  double bytes = (double) nmax_alloc * (wp * NPF + wr + wc * NCF + 2 + 3 * wp) * sizeof(double);
  bytes += (double) nmax_alloc * (wr + 3 * wc) * sizeof(int);
  bytes += (double) (pore_i.capacity() + pore_s.capacity() + chan_i.capacity() +
                     chan_s.capacity()) * sizeof(int);
  return bytes;
}
