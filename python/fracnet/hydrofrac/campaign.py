"""The hydraulic-fracture validation campaign (``make validate-hydraulics``, docs/hydraulics.md).

Stages, each measured against closed forms built from the model's own properties
(:mod:`fracnet.analysis.kgd_reference`):

a. intact modulus E' of the calibrated material (elastic compression, bonds unbreakable);
b. Sneddon: the flaw pressurised with unbreakable bonds; dV/dp = 2 pi l0^2 / E';
c. toughness: toughness-dominated breakdown of slits l0 = 1, 1.5, 2 cm -- the cracks
   take Table 2's aperture a_c0 + lambda w, whose conductance keeps the pressure in the
   fracture uniform while the rock's stays that of the intact aperture (no extra leak-off):
   (p_b - sigma0) (pi l0)^(1/2) per slit, and the K_R curve p_net (pi l)^(1/2) against the
   crack extension while they grow;
d. breakdown time of every run against (S_f p_b + C_flaw p_net) / Q;
e. KGD: three specimens (seeds) at the paper's rate, against the toughness-viscosity
   transition solution with E', the toughness on the K_R curve at the extension reached and
   the measured leak-off: half-length per wing, net pressure and opening at the well;
f. a viscosity-dominated case (K near the M-vertex);
g. mass: the balance of every run, and the opening against injected plus unfilled volume;
h. the paper's Eq. 26 curves as published.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fracnet.hydrofrac import measure as M
from fracnet.hydrofrac.runner import FluidSettings, InjectionSettings, run_injection
from fracnet.materials import CALIBRATED as MATERIAL
from fracnet.repo import DECK_CWD, git_commit


@dataclass(frozen=True)
class Plan:
    """Sizes, rates and times of the campaign (``full`` or ``quick``)."""

    name: str
    kgd_preset: str  # specimen presets (inputs/...)
    ucs_preset: str
    seeds: tuple[int, ...]
    slits: tuple[float, ...]  # half-lengths of the toughness slits (m)
    toughness_seeds: tuple[int, ...] = (0,)  # specimens per slit length
    Q: float = 4.0e-6  # KGD total rate (the paper's q')
    mu: float = 1.0e-3
    confine: float = 1.0e6
    dt: float = 2.0e-6
    density_scale: float = 400.0
    kgd_tinject: float = 1.0
    sneddon_tinject: float = 0.012
    toughness_Q: float = 1.6e-5
    toughness_tinject: float = 0.5
    viscous_mu: float = 1.0
    viscous_Q: float = 1.6e-5
    viscous_tinject: float = 0.6
    # the viscous case at the KGD's confinement and at one comparable with the viscous
    # pressure scale (12 mu E'^2 / t)^(1/3), where the fluid lag should be smaller
    viscous_confines: tuple[float, ...] = (1.0e6, 50.0e6)
    # the confined run stops at this injection time, not at the edge zone: loading the walls
    # to 50 MPa at once breaks a few bonds at a wall, which the edge stop would take for the
    # fracture (the wings measure ignores cracks not connected to the flaw)
    viscous_confined_tinject: float = 0.5
    dump_time: float = 0.01  # pore tables every ... s
    every_n: tuple[int, ...] = (1, 2, 5, 10, 20, 50, 100)  # the coupling study
    every_n_tinject: float = 0.06
    check_tinject: float = 0.1  # the time-step and mass-scaling check
    real_density_check: bool = True  # ... also without mass scaling (400 x the steps)
    every: int = 10  # fluid update every N steps (the predictor in between)
    a_res: float = 2.0e-6
    edge_fraction: float = 0.2  # stop when a crack comes within this fraction of W of a side

    def scaled(self, **kw) -> Plan:
        return dataclasses.replace(self, **kw)


FULL = Plan(
    name="full",
    kgd_preset="inputs/lab/kgd_specimen.toml",
    ucs_preset="inputs/lab/ucs_specimen.toml",
    seeds=(0, 1, 2, 3, 4),
    slits=(0.01, 0.015, 0.02),
    toughness_seeds=(0, 1, 2, 3, 4),
)
QUICK = Plan(
    name="quick",
    kgd_preset="inputs/lab/quick/kgd_specimen.toml",
    ucs_preset="inputs/lab/quick/ucs_specimen.toml",
    seeds=(0,),
    slits=(0.005, 0.0075),
    kgd_tinject=0.25,
    toughness_tinject=0.15,
    viscous_tinject=0.2,
    sneddon_tinject=0.006,
    real_density_check=False,
)


def _ranks_of(run_dir: Path) -> int:
    """MPI ranks of a run, from the command it recorded (``mpirun -np N``; else 1; 0 when
    the run recorded no command)."""
    cmd = run_dir / "command.txt"
    if not cmd.is_file():
        return 0  # unknown (a run directory from before command.txt)
    m = re.search(r"-np\s+(\d+)", cmd.read_text())
    return int(m.group(1)) if m else 1


def source_commit() -> str:
    """The commit of the sources that ran (``+dirty`` when the tree has changes)."""
    return str(git_commit())


def _log(msg: str) -> None:
    print(msg, flush=True)


@dataclass
class Campaign:
    """State of one campaign run: its directory, plan, material and results."""

    out: Path
    plan: Plan
    nprocs: int = 2
    material_path: Path = MATERIAL
    results: dict = field(default_factory=dict)
    specimens: dict = field(default_factory=dict)
    t_start: float = field(default_factory=time.perf_counter)

    def __post_init__(self) -> None:
        from fracnet.materials import load_material

        self.out = Path(self.out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.material = load_material(self.material_path)
        self.results.setdefault("plan", dataclasses.asdict(self.plan))
        self.results.setdefault("runs", {})
        import hashlib

        self.results["material_sha256"] = hashlib.sha256(
            self.material_path.read_bytes()
        ).hexdigest()

    # ------------------------------------------------------------------ helpers
    def elapsed(self) -> float:
        return time.perf_counter() - self.t_start

    def save(self) -> Path:
        path = self.out / "hydraulics.json"
        path.write_text(json.dumps(_jsonable(self.results), indent=1) + "\n")
        return path

    def specimen(self, key: str, seed: int, half_length: float | None = None) -> Path:
        """Generate (once) the KGD specimen with ``seed`` and a flaw of ``half_length``."""
        from fracnet.specimen.build import generate, write_specimen
        from fracnet.specimen.params import load_params

        name = f"{key}_s{seed}" + (f"_l{half_length * 1e3:g}mm" if half_length else "")
        d = self.out / "specimens" / name
        if (d / "network.txt").is_file() and name in self.specimens:
            return d
        params = load_params(DECK_CWD / self.plan.kgd_preset)
        flaw = params.flaws[0]
        if half_length is not None:
            flaw = dataclasses.replace(flaw, length=2 * half_length)
        params = dataclasses.replace(params, seed=seed, flaws=(flaw,), plots=False)
        if not (d / "network.txt").is_file():
            from fracnet.specimen.flaws import contact_points

            t0 = time.perf_counter()
            spec = generate(params)
            write_specimen(spec, d, plots=False)
            s = spec.summary
            # the slit opens up to its last unbonded contact: the effective half-length
            cut = spec.flaw_cut[0]
            along, _ = M.Slit(tuple(flaw.centre), flaw.length, flaw.angle).coordinates(
                contact_points(spec.x, spec.r, cut)
            )
            info = {
                "seed": seed,
                "width": params.width,
                "height": params.height,
                "flaw": dataclasses.asdict(flaw),
                "particles": s["particles"]["count"],
                "radius_mean": s["particles"]["radius_mean"],
                "effective_half_length": float(np.max(np.abs(along))),
                "porosity": s["particles"]["porosity"],
                "pores": s["network"]["pores"],
                "wall_time": time.perf_counter() - t0,
            }
            (d / "info.json").write_text(json.dumps(info, indent=1) + "\n")
        self.specimens[name] = {**json.loads((d / "info.json").read_text()), "dir": str(d)}
        return d

    def settings(
        self, *, Q, mu, tinject, breaking=True, crack="residual", confine=None
    ) -> InjectionSettings:
        p = self.plan
        spec = self.specimens[next(iter(self.specimens))]
        width = spec["width"]
        dump_every = max(1, int(round(p.dump_time / p.dt)))
        return InjectionSettings(
            Q=Q,
            confine=p.confine if confine is None else confine,
            dt=p.dt,
            density_scale=p.density_scale,
            tinject=tinject,
            every=max(1, int(round(2e-4 / p.dt))),
            dump_every=dump_every,
            chunk=dump_every,
            edge=p.edge_fraction * width,
            ghost=0.15 * width,
            breaking=breaking,
            fluid=FluidSettings(
                model="mass", viscosity=mu, crack=crack, a_res=p.a_res, every=p.every
            ),
        )

    def inject(self, name: str, specimen: Path, settings: InjectionSettings, **record) -> Path:
        """Run one injection (skipped if its directory holds a finished run)."""
        d = self.out / "runs" / name
        done = d / "done.json"
        if done.is_file():
            rec = json.loads(done.read_text())
            self.results["runs"][name] = rec.get("commit", "unknown")
            self.results.setdefault("run_wall_times", {})[name] = rec["wall_time"]
            self.results.setdefault("run_ranks", {})[name] = _ranks_of(d)
            _log(f"  {name}: done before ({rec['wall_time']:.0f} s)")
            return d
        _log(
            f"  {name}: Q {settings.Q:g} m^2/s, mu {settings.fluid.viscosity:g} Pa s, "
            f"up to {settings.tinject:g} s of injection (elapsed {self.elapsed() / 60:.1f} min)"
        )
        run = run_injection(specimen, d, self.material, settings, nprocs=self.nprocs)
        h, _ = M.read_history(d / "history.txt")
        _log(
            f"  {name}: {h['time'][-1]:.4g} s injected, {int(h['cracks'][-1])} cracks, "
            f"{run.wall_time:.0f} s wall"
        )
        commit = source_commit()
        self.results["runs"][name] = commit
        self.results.setdefault("run_wall_times", {})[name] = run.wall_time
        self.results.setdefault("run_ranks", {})[name] = _ranks_of(d)
        done.write_text(json.dumps({"wall_time": run.wall_time, "commit": commit, **record}) + "\n")
        return d

    # ------------------------------------------------------------------ stages
    def intact_modulus(self) -> None:
        """E' and nu of the calibrated material, bonds unbreakable, platen strain 4e-4."""
        from fracnet.lab.results import analyse_run
        from fracnet.lab.runner import LabSettings, run_lab_test
        from fracnet.specimen.build import generate, write_specimen
        from fracnet.specimen.params import load_params

        d = self.out / "specimens" / "ucs"
        if not (d / "specimen.data").is_file():
            write_specimen(generate(load_params(DECK_CWD / self.plan.ucs_preset)), d, plots=False)
        run_dir = self.out / "runs" / "elastic"
        if not (run_dir / "curve.txt").is_file():
            run_lab_test(
                "ucs",
                d,
                run_dir,
                self.material,
                LabSettings(breaking=False, max_strain=4e-4, dt=5e-8),
                nprocs=self.nprocs,
            )
        res = analyse_run(run_dir, "ucs")
        self.results["intact"] = {"E_prime": res.E_2d, "E": res.E, "nu": res.nu}
        _log(f"  intact E' = {res.E_2d / 1e9:.1f} GPa (E {res.E / 1e9:.1f} GPa, nu {res.nu:.3f})")

    def sneddon(self) -> None:
        p = self.plan
        spec = self.specimen("kgd", p.seeds[0])
        info = self.specimens[f"kgd_s{p.seeds[0]}"]
        st = self.settings(Q=p.Q, mu=p.mu, tinject=p.sneddon_tinject, breaking=False)
        st = dataclasses.replace(st, dump_every=max(1, st.dump_every // 5))
        d = self.inject("sneddon", spec, st)
        self.results["sneddon"] = analyse_sneddon(d, info, self.results["intact"]["E_prime"])

    def toughness(self) -> None:
        p = self.plan
        out = {}
        for l0 in p.slits:
            for seed in p.toughness_seeds:
                spec = self.specimen("slit", seed, l0)
                info = self.specimens[f"slit_s{seed}_l{l0 * 1e3:g}mm"]
                st = self.settings(
                    Q=p.toughness_Q, mu=p.mu, tinject=p.toughness_tinject, crack="paper"
                )
                # seed 0 keeps the name of the single-specimen campaigns (its run is reused)
                name = f"toughness_l{l0 * 1e3:g}mm" + (f"_s{seed}" if seed else "")
                d = self.inject(name, spec, st)
                run = analyse_growth(
                    d, info, self.results["intact"]["E_prime"], p, Q=p.toughness_Q, mu=p.mu
                )
                run["seed"] = seed
                out[f"{l0 * 1e3:g}/s{seed}"] = run
        self.results["toughness"] = out

    def kgd(self) -> None:
        p = self.plan
        out = {}
        for seed in p.seeds:
            spec = self.specimen("kgd", seed)
            info = self.specimens[f"kgd_s{seed}"]
            st = self.settings(Q=p.Q, mu=p.mu, tinject=p.kgd_tinject)
            d = self.inject(f"kgd_s{seed}", spec, st)
            out[str(seed)] = analyse_growth(
                d, info, self.results["intact"]["E_prime"], p, Q=p.Q, mu=p.mu
            )
        self.results["kgd"] = out

    def viscous(self) -> None:
        p = self.plan
        spec = self.specimen("kgd", p.seeds[0])
        info = self.specimens[f"kgd_s{p.seeds[0]}"]
        out = {}
        for c in p.viscous_confines:
            st = self.settings(Q=p.viscous_Q, mu=p.viscous_mu, tinject=p.viscous_tinject, confine=c)
            # the run at the campaign's confinement keeps its earlier name (reused)
            name = "viscous" if c == p.confine else f"viscous_{c / 1e6:g}MPa"
            if c != p.confine:
                st = dataclasses.replace(st, edge=0.0, tinject=p.viscous_confined_tinject)
            d = self.inject(name, spec, st)
            out[f"{c / 1e6:g} MPa"] = analyse_growth(
                d, info, self.results["intact"]["E_prime"], p, Q=p.viscous_Q, mu=p.viscous_mu
            )
        self.results["viscous"] = out

    def coupling(self) -> None:
        """The largest stable fluid interval N with the predictor, and without it at N = 10."""
        p = self.plan
        spec = self.specimen("kgd", p.seeds[0])
        out = {}
        cases = [(n, "") for n in p.every_n] + [(10, "predictor no")]
        for n, extra in cases:
            st = self.settings(Q=p.Q, mu=p.mu, tinject=p.every_n_tinject)
            st = dataclasses.replace(
                st, fluid=dataclasses.replace(st.fluid, every=n, extra=extra), dump_every=10**9
            )
            name = f"every_{n}" + ("_held" if extra else "")
            try:
                d = self.inject(name, spec, st)
            except RuntimeError as exc:
                msg = next((ln for ln in str(exc).splitlines() if "ERROR" in ln), str(exc))
                out[name] = {"every": n, "predictor": not extra, "stable": False, "error": msg}
                _log(f"  {name}: unstable ({msg[:120]})")
                continue
            h, _ = M.read_history(d / "history.txt")
            wall = json.loads((d / "done.json").read_text())["wall_time"]
            out[name] = {
                "every": n,
                "predictor": not extra,
                "stable": True,
                "t_end": float(h["time"][-1]),
                "max_pressure": float(h["max_pressure"].max()),
                "cracks": int(h["cracks"][-1]),
                "time": h["time"].tolist(),
                "pressure": h["max_pressure"].tolist(),
                "wall_time": wall,
            }
        ref = out.get("every_1")
        for v in out.values():
            v["completed"] = v["stable"]
            if ref and v.get("stable"):
                pr = np.interp(ref["time"], v["time"], v["pressure"])
                v["pressure_rms_vs_every_1"] = float(
                    np.sqrt(np.mean((pr - np.asarray(ref["pressure"])) ** 2)) / ref["max_pressure"]
                )
                # stable: it completed and its pressure history stays within 5 % (rms) of the
                # every-step coupling (an unstable coupling that survives shows as spurious
                # pressure and cracks)
                v["stable"] = v["pressure_rms_vs_every_1"] <= 0.05
        self.results["coupling"] = out

    def steps_check(self) -> None:
        """The campaign's step and mass scaling against half the step, and against a quarter
        of the mass scaling at half the step (the same step relative to sqrt(m/k)), and
        (``real_density_check``) real densities at the same step relative to sqrt(m/k):
        breakdown time and pressure, cracks and wing lengths after ``check_tinject``."""
        p = self.plan
        spec = self.specimen("kgd", p.seeds[0])
        info = self.specimens[f"kgd_s{p.seeds[0]}"]
        variants = {
            "campaign": (p.dt, p.density_scale),
            "half_step": (0.5 * p.dt, p.density_scale),
            "quarter_mass": (0.5 * p.dt, 0.25 * p.density_scale),
        }
        if p.real_density_check:
            variants["real_density"] = (p.dt / math.sqrt(p.density_scale), 1.0)
        out = {}
        for name, (dt, scale) in variants.items():
            camp = dataclasses.replace(self.plan, dt=dt, density_scale=scale)
            saved, self.plan = self.plan, camp
            try:
                st = self.settings(Q=p.Q, mu=p.mu, tinject=p.check_tinject)
            finally:
                self.plan = saved
            d = self.inject(f"check_{name}", spec, st)
            g = analyse_growth(d, info, self.results["intact"]["E_prime"], p, Q=p.Q, mu=p.mu)
            out[name] = {
                "dt": dt,
                "density_scale": scale,
                "breakdown_time": g["breakdown_time"],
                "breakdown_pressure": g["breakdown_pressure"],
                "cracks": g["cracks"],
                "wings_end": [w[-1] for w in g["wing_lengths"]],
                "p_net_end": g["p_net"][-1],
            }
        self.results["steps_check"] = out

    def compare(self) -> None:
        """The closed forms with the measured E', toughness and leak-off."""
        self.results["summary"] = summarize(self.results)

    def run(
        self,
        stages=(
            "intact_modulus",
            "coupling",
            "sneddon",
            "toughness",
            "kgd",
            "viscous",
            "compare",
        ),
    ) -> dict:
        for k, name in enumerate(stages, start=1):
            _log(f"[{k}/{len(stages)}] {name} (elapsed {self.elapsed() / 60:.1f} min)")
            getattr(self, name)()
            self.save()
        self.results["wall_time"] = self.elapsed()
        self.results["nprocs"] = self.nprocs
        self.save()
        return self.results


# ---------------------------------------------------------------------- analyses


def _slit(info: dict) -> M.Slit:
    f = info["flaw"]
    return M.Slit(tuple(f["centre"]), f["length"], f.get("angle", 0.0))


def _frames_and_history(d: Path):
    h, meta = M.read_history(d / "history.txt")
    frames = M.read_pore_frames(d / "pores.dump", meta.get("t0", 0.0))
    return h, meta, frames


def profile_shape_misfits(s: np.ndarray, w: np.ndarray, half_length: float) -> dict:
    """How well three shapes, each scaled to the measured opening ``w`` at positions ``s``
    over the slit (|s| < half_length) by least squares, fit it: the rms misfit relative to
    the rms of ``w`` for Sneddon's ellipse (1 - s^2/l^2)^(1/2), a triangle 1 - |s|/l and a
    uniform opening; nan with fewer than three finite points.  The opening is elliptical
    when the ellipse fits best."""
    s, w = np.asarray(s, dtype=float), np.asarray(w, dtype=float)
    on = (np.abs(s) < half_length) & np.isfinite(w)
    out = {"points": int(on.sum()), "ellipse_scale": math.nan}
    x = s[on] / half_length
    shapes = {
        "ellipse": np.sqrt(np.clip(1.0 - x * x, 0.0, None)),
        "triangle": 1.0 - np.abs(x),
        "uniform": np.ones_like(x),
    }
    for name, f in shapes.items():
        if on.sum() < 3 or not (f @ f) > 0:
            out[name] = math.nan
            continue
        k = float(w[on] @ f / (f @ f))
        out[name] = float(np.sqrt(np.mean((w[on] - k * f) ** 2)) / np.sqrt(np.mean(w[on] ** 2)))
        if name == "ellipse":
            out["ellipse_scale"] = k  # of the ellipse's amplitude fitted to w
    fits = [out[n] for n in shapes]
    out["elliptical"] = bool(np.all(np.isfinite(fits)) and out["ellipse"] == min(fits))
    return out


def analyse_sneddon(d: Path, info: dict, E_prime: float) -> dict:
    """Compliance of the pressurised slit (bonds unbreakable) and the shape of its opening."""
    from fracnet.analysis import kgd_reference as ref

    h, meta, frames = _frames_and_history(d)
    slit = _slit(info)
    confine = meta.get("confine", 1e6)
    # the flaw is loaded once its pressure exceeds the confinement: fit above that
    above = [f for f in frames if M.injection_pressure(f[1]) > confine * 1.5]
    slope, corr = M.slit_compliance(above, M.injection_pressure, confine)
    l0 = slit.half_length
    predicted = ref.sneddon_compliance(l0, E_prime)
    l_eff = info.get("effective_half_length", l0)
    predicted_eff = ref.sneddon_compliance(l_eff, E_prime)
    # opening profile along the slit between the first loaded and the last frame: the normal
    # displacement of the pore centres beside the slit (0.5-3 diameters away), bins of one
    # diameter; its shape against sqrt(l0^2 - s^2) over the slit
    r = 2.0 * info["radius_mean"]
    pos, widths = M.opening_profile(above[0][1], above[-1][1], slit, r, (0.5 * r, 3.0 * r))
    p_net = M.injection_pressure(above[-1][1]) - confine
    dp = p_net - M.injection_pressure(above[0][1]) + confine
    ellipse = 4.0 * dp / E_prime * np.sqrt(np.clip(l0 * l0 - pos * pos, 0, None))
    shape = profile_shape_misfits(pos, widths, l0)
    # the fitted ellipse along the slit, and its amplitude over Sneddon's at the faces
    fitted = shape["ellipse_scale"] * np.sqrt(np.clip(1.0 - (pos / l0) ** 2, 0, None))
    shape["amplitude_over_sneddon"] = shape["ellipse_scale"] / (4.0 * dp * l0 / E_prime)
    return {
        "half_length": l0,
        "compliance": slope,
        "correlation": corr,
        "compliance_sneddon": predicted,
        "ratio": slope / predicted,
        "effective_half_length": l_eff,
        "compliance_sneddon_effective": predicted_eff,
        "ratio_effective": slope / predicted_eff,
        "E_prime_from_compliance": 2 * math.pi * l0 * l0 / slope if slope > 0 else math.nan,
        "E_prime_intact": E_prime,
        "profile_s": pos.tolist(),
        "profile_w": widths.tolist(),
        "profile_ellipse": ellipse.tolist(),
        "profile_misfit": shape,
        "profile_fitted": fitted.tolist(),
        "p_range": [M.injection_pressure(above[0][1]) - confine, p_net],
        "frames_used": len(above),
        "balance": M.mass_balance(h),
    }


def analyse_growth(d: Path, info: dict, E_prime: float, plan: Plan, Q: float, mu: float) -> dict:
    """Breakdown, the wings, net pressure, opening at the well and leak-off of one run."""
    from fracnet.analysis import kgd_reference as ref

    h, meta, frames = _frames_and_history(d)
    slit = _slit(info)
    l0 = slit.half_length
    confine = meta.get("confine", 1e6)
    from fracnet.network import read_network

    breaks = M.read_breaks(d)
    bd = M.breakdown(h)
    times = np.array([t for t, _ in frames])
    ref0 = frames[0][1]
    network = read_network(Path(info["dir"]) / "network.txt")
    seeds = ref0[ref0[:, M.PORE["kind"]] == 1, 0]
    wings = M.fracture_wings(network, breaks, meta.get("t0", 0.0), ref0[:, 1:3], seeds, slit, times)
    p_net = np.interp(times, h["time"], h["max_pressure"]) - confine
    r = 2.0 * info["radius_mean"]
    w0 = M.strip_opening(frames, slit, 2 * r, 3 * r)
    vol = M.volume_split(frames)
    storage = M.injection_storage(frames[0][1], 6.5e9)
    t_b_pred = (
        ref.breakdown_time(Q, l0, E_prime, bd.pressure - confine, confine, storage)
        if math.isfinite(bd.time)
        else math.nan
    )
    mean_l = wings.mean(axis=0)
    K_app = p_net * np.sqrt(math.pi * mean_l)
    # the fluid front at the end against the crack tips (the fluid lag: the farthest pore of
    # the fracture above the confinement, i.e. holding it open), and the lag
    # parameter sigma0 / p_mu with the viscous scale p_mu = (12 mu E'^2 / t)^(1/3): the
    # no-lag KGD solutions hold where it is not small (Garagash & Detournay 2000)
    last = frames[-1][1]
    if len(last) != network.n_pores:
        raise ValueError(f"{d}: the pore table has {len(last)} rows, the network {network.n_pores}")
    fracture = M.fracture_pores(network, breaks, meta.get("t0", 0.0), seeds, times[-1])
    front = M.fluid_front(last, slit, fracture, confine)
    t_last = times[-1] if times[-1] > 0 else math.nan
    lag_parameter = confine / (12.0 * mu * E_prime**2 / t_last) ** (1.0 / 3.0)
    # the same with the fluid that left the flaw for the rock before breakdown (measured)
    # the pore tables are 0.01 s apart: bracket the leak-off at breakdown by the frames
    # before and after it (the first interval holds most breakdowns of the slits)
    leak_b = [0.0, 0.0]
    if math.isfinite(bd.time):
        before = times <= bd.time
        after = times >= bd.time
        rf = np.asarray(vol.rock_fluid, dtype=float)
        leak_b = [
            float(rf[before][-1]) if before.any() else 0.0,
            float(rf[after][0]) if after.any() else float(rf[-1]),
        ]
    return {
        "half_length0": l0,
        "width": info["width"],
        "Q": Q,
        "mu": mu,
        "breakdown_time": bd.time,
        "breakdown_pressure": bd.pressure,
        "breakdown_toughness": (bd.pressure - confine) * math.sqrt(math.pi * l0),
        "breakdown_time_predicted": t_b_pred,
        "leakoff_at_breakdown": leak_b,
        "breakdown_time_predicted_with_leakoff": [t_b_pred + v / Q for v in leak_b],
        "storage": storage,
        "confine": confine,
        "fluid_front": front.tolist(),
        "front_over_tip": (front / wings[:, -1]).tolist(),
        "lag_parameter": lag_parameter,
        "times": times.tolist(),
        "wing_lengths": wings.tolist(),
        "p_net": p_net.tolist(),
        "w0": w0.tolist(),
        "K_apparent": K_app.tolist(),
        "extension": (mean_l - l0).tolist(),
        "fracture_fluid": vol.fracture_fluid.tolist(),
        "rock_fluid": vol.rock_fluid.tolist(),
        "unfilled": vol.unfilled.tolist(),
        "t_end": float(h["time"][-1]),
        "cracks": int(h["cracks"][-1]),
        "balance": M.mass_balance(h),
    }


def compare_with_transition(
    run: dict, E_prime: float, K_IC: float, C_L: float, resistance: tuple | None = None
) -> dict:
    """The run's wings, net pressure and opening over 2 l0 <= l <= W/4 against the
    transition solution (mean ratios, power-law exponent per wing) with the toughness K_IC;
    with ``resistance`` = (K0, slope) also against the solution at each frame's own
    K_R = K0 + slope (l - l0) (``framewise``: the quasi-static fracture answers the
    toughness it has now; exact at the K-vertex, where l and p depend on the current
    volume and toughness only)."""
    from fracnet.analysis import kgd_reference as ref

    t = np.asarray(run["times"])
    wings = np.asarray(run["wing_lengths"])
    l0, W = run["half_length0"], run["width"]
    mean_l = wings.mean(axis=0)
    window = (t > 0) & (mean_l >= 2 * l0) & (mean_l <= W / 4)
    out = {"window_frames": int(window.sum()), "K_IC": K_IC, "C_L": C_L}
    if window.sum() < 2:
        return out
    sol = ref.kgd_solution(t[window], E_prime, run["mu"], K_IC, run["Q"], C_L)
    out["K"] = sol.K
    out["l_ratio_wings"] = [float(np.mean(w[window] / sol.half_length)) for w in wings]
    out["p_ratio"] = float(np.mean(np.asarray(run["p_net"])[window] / sol.p_net))
    out["w0_ratio"] = float(np.mean(np.asarray(run["w0"])[window] / sol.w0))
    exps = []
    for w in wings:
        tw, lw = t[window], w[window]
        if np.unique(tw).size >= 2 and np.all(lw > 0):
            exps.append(float(np.polyfit(np.log(tw), np.log(lw), 1)[0]))
    out["exponents"] = exps
    tw, lm = t[window], mean_l[window]
    out["exponent_mean"] = (
        float(np.polyfit(np.log(tw), np.log(lm), 1)[0]) if np.unique(tw).size >= 2 else math.nan
    )
    out["l_ratio_mean"] = float(np.mean(lm / sol.half_length))
    out["t_window"] = [float(t[window][0]), float(t[window][-1])]
    if resistance is not None:
        k0, slope = resistance
        ks = k0 + slope * (lm - l0)
        sols = [ref.kgd_solution([tk], E_prime, run["mu"], kk, run["Q"], C_L) for tk, kk in
                zip(tw, ks, strict=True)]  # fmt: skip
        lf = np.array([float(np.asarray(x.half_length)[0]) for x in sols])
        pf = np.array([float(np.asarray(x.p_net)[0]) for x in sols])
        wf = np.array([float(np.asarray(x.w0)[0]) for x in sols])
        out["framewise"] = {
            "K_range": [float(ks.min()), float(ks.max())],
            "l_ratio_mean": float(np.mean(lm / lf)),
            "p_ratio": float(np.mean(np.asarray(run["p_net"])[window] / pf)),
            "w0_ratio": float(np.mean(np.asarray(run["w0"])[window] / wf)),
        }
    return out


def resistance_curve(toughness: dict) -> dict:
    """K_R against crack extension from the toughness runs (uniform pressure: low viscosity):
    K = p_net (pi l)^(1/2) at every pore table after breakdown, l the mean of the wings, and
    a straight-line fit K_R = K_0 + k' (l - l0)."""
    da, K = [], []
    for run in toughness.values():
        ext = np.asarray(run["extension"])
        k = np.asarray(run["K_apparent"])
        t = np.asarray(run["times"])
        grown = (t > (run["breakdown_time"] or np.inf)) & (ext > 0)
        da += ext[grown].tolist()
        K += k[grown].tolist()
    out = {
        "extension": da,
        "K": K,
        "breakdown": [r["breakdown_toughness"] for r in toughness.values()],
    }
    if len(da) >= 2 and np.ptp(da) > 0:
        slope, k0 = np.polyfit(da, K, 1)
        out.update(K0=float(k0), slope=float(slope))
    return out


def breakdown_toughness_by_slit(toughness: dict) -> dict:
    """Mean, sample standard deviation and values of K at breakdown per slit half-length
    (keys ``"<l0 in mm>/s<seed>"``: the specimens of one length)."""
    groups: dict[str, list[float]] = {}
    for key, run in toughness.items():
        k = run.get("breakdown_toughness")
        groups.setdefault(key.split("/")[0], [])
        if k is not None and math.isfinite(k):
            groups[key.split("/")[0]].append(float(k))
    out = {}
    for l0, ks in groups.items():
        out[l0] = {
            "values": ks,
            "mean": float(np.mean(ks)) if ks else math.nan,
            "std": float(np.std(ks, ddof=1)) if len(ks) >= 2 else math.nan,
        }
    return out


def carter_coefficient(run: dict) -> float:
    """C_L from the fluid that left the fracture for the rock after breakdown, with the
    history of the mean wing length (Carter: every point leaks since the tip passed it)."""
    from fracnet.analysis import kgd_reference as ref

    t = np.asarray(run["times"])
    length = np.asarray(run["wing_lengths"]).mean(axis=0)
    leak = np.asarray(run["rock_fluid"])
    keep = t > 0
    if keep.sum() < 2:
        return math.nan
    length = np.maximum.accumulate(length[keep])
    return ref.carter_leakoff_coefficient(leak[keep], t[keep], length)


def summarize(results: dict) -> dict:
    """Sneddon, toughness, breakdown times, KGD and the viscous case against the closed forms."""
    E_prime = results["intact"]["E_prime"]
    out: dict = {"E_prime": E_prime}
    if "toughness" in results:
        kr = resistance_curve(results["toughness"])
        out["resistance"] = kr
        out["breakdown_toughness_by_slit"] = by_slit = breakdown_toughness_by_slit(
            results["toughness"]
        )
        means = [v["mean"] for v in by_slit.values() if math.isfinite(v["mean"])]
        # constant within +-x: the largest deviation of a slit's mean from the mean of all
        out["breakdown_toughness_deviation"] = (
            float(max(abs(m / np.mean(means) - 1.0) for m in means))
            if len(means) >= 2
            else math.nan
        )
    # the breakdown-time formula assumes a uniform pressure in the flaw: the runs at low
    # and at the paper's viscosity, not the viscosity-dominated one
    runs = {}
    for group in ("toughness", "kgd"):
        for key, run in results.get(group, {}).items():
            runs[f"{group}_{key}"] = run
    out["breakdown_times"] = {
        k: {
            "measured": r["breakdown_time"],
            "predicted": r["breakdown_time_predicted"],
            "predicted_with_leakoff": r.get("breakdown_time_predicted_with_leakoff"),
        }
        for k, r in runs.items()
    }
    kr = out.get("resistance", {})
    for group in ("kgd", "viscous"):
        items = results.get(group, {})
        comp = {}
        for key, run in items.items():
            ext = np.asarray(run["extension"])
            t = np.asarray(run["times"])
            mean_l = np.asarray(run["wing_lengths"]).mean(axis=0)
            window = (t > 0) & (mean_l >= 2 * run["half_length0"]) & (mean_l <= run["width"] / 4)
            da = float(np.mean(ext[window])) if window.any() else float(np.max(ext, initial=0))
            K_use = kr["K0"] + kr["slope"] * da if "K0" in kr else run["breakdown_toughness"]
            C_L = carter_coefficient(run)
            comp[key] = compare_with_transition(
                run,
                E_prime,
                K_use,
                C_L if math.isfinite(C_L) else 0.0,
                (kr["K0"], kr["slope"]) if "K0" in kr else None,
            )
            comp[key]["extension_used"] = da
        out[group] = comp
    return out


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return None if not math.isfinite(float(x)) else float(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, Path):
        return str(x)
    return x
