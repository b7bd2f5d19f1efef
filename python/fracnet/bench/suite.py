"""The measurements of ``make bench`` (bench/README.md), each a function returning a
JSON-ready dict.

1. ``fluid_cost``: the step with ``fix pore/network`` every 1 and every 10 steps relative to
   the same run without it, at several specimen sizes (gbm/2d; bpm/rotational at the first);
2. ``bond_cost``: gbm/2d against bpm/rotational per particle-step, same specimen and deck;
3. ``parallel``: 1 against 2 ranks with the fix on (efficiency), and the peak memory per rank
   at two sizes (is it proportional to the atoms a rank owns?);
4. ``schemes``: the paper's ``limited`` at the matrix step and ``explicit`` at the crack step
   (Eq. 19), and the mass model's implicit solve, on a small injection case: wall time,
   cracks, pressure, conjugate-gradient iterations;
4b. ``hydraulic``: a KGD-size run (the laboratory's 20 x 20 cm specimen, the injection of
   docs/hydraulics.md) against the DEM alone: cost per step with the fluid every step and
   every 10 steps with the predictor, the solver's iterations and the fix's cost per update;
5. ``generation``: specimen and pore-network generation (Python);
6. ``case_a``: time to solution of the paper's case A (0.28 s simulated), ``--full`` only;
7. ``instructions`` (on request): the ratios of section 1 in instructions counted by
   callgrind, which the load of a shared machine does not change;
8. ``comm`` (on request): what the fix sends at 1, 2 and 4 ranks (``comm_stats yes``) and
   the parallel-efficiency model at 64-1024 ranks built on it (``fracnet.bench.comm_model``).
"""

from __future__ import annotations

import dataclasses
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fracnet.bench import cases
from fracnet.bench.timing import (
    RunTiming,
    count_instructions,
    load_average,
    median,
    median_timing,
    time_lammps,
    time_python,
)
from fracnet.repo import INPUTS

VARIANTS = {"nofix": None, "every1": 1, "every10": 10}


@dataclass
class Settings:
    """Sizes, step counts and repetitions of one ``make bench``."""

    sizes: tuple[int, ...] = (10_000, 40_000, 160_000)
    steps: dict[int, int] = field(default_factory=lambda: {10_000: 400, 40_000: 100, 160_000: 30})
    reps: int = 3
    bpm_size: int = 10_000  # bpm/rotational is measured at this size only
    parallel_size: int = 40_000
    parallel_variants: tuple[str, ...] = ("nofix", "every1", "every10")
    memory_sizes: tuple[int, int] = (10_000, 40_000)
    generation_disks: int = 100_000
    generation_reps: int = 1
    scheme_steps: int = 2000
    scheme_reps: int = 3
    case_a_check_steps: int = 2000
    case_a_nprocs: tuple[int, ...] = (1, 2)
    case_a_time: float = cases.CASE_A_TIME  # simulated injection time of the full run (s)
    case_a_consolidation: int = 20_000  # steps without fluid before the injection
    case_a_scale: float = 1.0  # < 1: a smaller case A (quick checks)
    instruction_size: int = 10_000
    instruction_steps: int = 100
    instruction_models: tuple[str, ...] = ("gbm/2d",)
    hydraulic_steps: int = 1000
    hydraulic_scale: float = 1.0
    hydraulic_instruction_steps: int = 200  # callgrind (0: none)
    comm_sizes: tuple[int, ...] = (10_000,)  # bench squares (40 000: no seed gives one body)
    comm_kgd: tuple[float, ...] = (1.0, 2.5)  # the KGD specimen scaled: 6 000 and 38 000 disks
    comm_steps: int = 200

    @classmethod
    def quick(cls) -> Settings:
        """A few seconds per section: checks the machinery, not the figures."""
        return cls(
            sizes=(1500,),
            steps={1500: 40},
            reps=1,
            bpm_size=1500,
            parallel_size=1500,
            parallel_variants=("every1",),
            memory_sizes=(1500, 3000),
            generation_disks=2000,
            scheme_steps=200,
            scheme_reps=1,
            case_a_check_steps=100,
            case_a_nprocs=(1,),
            case_a_time=1.0e-5,
            case_a_consolidation=100,
            case_a_scale=0.4,
            instruction_size=1500,
            instruction_steps=20,
            hydraulic_steps=40,
            hydraulic_scale=0.4,
            hydraulic_instruction_steps=20,
            comm_sizes=(1500,),
            comm_kgd=(),
            comm_steps=40,
        )

    def steps_for(self, disks: int) -> int:
        return self.steps.get(disks, max(10, 10 * round(4.0e5 / disks)))


class Runs:
    """Timed runs by (disks, model, variant, nprocs), measured once per ``make bench``."""

    def __init__(self, root: Path, settings: Settings):
        self.root = Path(root)
        self.settings = settings
        self.store: dict[tuple, list[RunTiming]] = {}
        self.specimens: dict[int, cases.BenchSpecimen] = {}

    def specimen(self, disks: int) -> cases.BenchSpecimen:
        if disks not in self.specimens:
            self.specimens[disks] = cases.bench_specimen(self.root / "specimens", disks)
        return self.specimens[disks]

    def run_once(self, disks: int, model: str, variant: str, nprocs: int) -> RunTiming:
        spec = self.specimen(disks)
        every = VARIANTS[variant]
        fluid = cases.fluid_fix(spec, every) if every else None
        steps = self.settings.steps_for(disks)
        deck = cases.mechanics_deck(spec, steps, model=model, fluid=fluid)
        name = f"{model.replace('/', '_')}_{variant}.in"
        t = time_lammps(deck, spec.path, nprocs=nprocs, name=name, timeout=7200)
        self.store.setdefault((disks, model, variant, nprocs), []).append(t)
        return t

    def get(self, disks: int, model: str, variant: str, nprocs: int = 1) -> list[RunTiming]:
        key = (disks, model, variant, nprocs)
        while len(self.store.get(key, [])) < self.settings.reps:
            self.run_once(*key)
        return self.store[key]

    def interleaved(self, disks: int, model: str, variants, nprocs: int = 1) -> None:
        """Measure several variants rep by rep, so that a change of load hits them alike."""
        for _ in range(self.settings.reps):
            for v in variants:
                if len(self.store.get((disks, model, v, nprocs), [])) < self.settings.reps:
                    self.run_once(disks, model, v, nprocs)


def _ms(t: float) -> float:
    return 1e3 * t


def fluid_cost(runs: Runs) -> dict:
    """Step cost with the fix every 1 and every 10 steps over the same run without it."""
    s = runs.settings
    rows, load0 = [], load_average()
    plan = [(n, "gbm/2d") for n in s.sizes] + [(s.bpm_size, "bpm/rotational")]
    for disks, model in plan:
        runs.interleaved(disks, model, VARIANTS)
        spec = runs.specimen(disks)
        med = {v: median([t.loop for t in runs.get(disks, model, v)]) for v in VARIANTS}
        best = {v: min(t.loop for t in runs.get(disks, model, v)) for v in VARIANTS}
        mod = {
            v: median([t.sections.get("Modify", 0.0) for t in runs.get(disks, model, v)])
            for v in VARIANTS
        }
        steps = runs.get(disks, model, "nofix")[0].steps
        rows.append(
            {
                "disks": spec.disks,
                "pores": spec.pores,
                "channels": spec.channels,
                "model": model,
                "steps": steps,
                "nofix_ms_per_step": _ms(med["nofix"] / steps),
                "every1_ms_per_step": _ms(med["every1"] / steps),
                "every10_ms_per_step": _ms(med["every10"] / steps),
                "every1_ratio": med["every1"] / med["nofix"],
                "every10_ratio": med["every10"] / med["nofix"],
                # the same from the fastest run of each (the least disturbed by other jobs)
                "every1_ratio_min": best["every1"] / best["nofix"],
                "every10_ratio_min": best["every10"] / best["nofix"],
                # the fix alone: Modify time over the Modify time of the other fixes
                "fluid_update_ms": _ms((mod["every1"] - mod["nofix"]) / steps),
                "fluid_update_ns_per_disk": 1e9
                * (mod["every1"] - mod["nofix"])
                / steps
                / spec.disks,
                "runs": {v: [t.loop for t in runs.get(disks, model, v)] for v in VARIANTS},
                "cpu_use": {v: [t.cpu_use for t in runs.get(disks, model, v)] for v in VARIANTS},
            }
        )
    return {"load_before": load0, "load_after": load_average(), "reps": s.reps, "rows": rows}


def bond_cost(runs: Runs) -> dict:
    """gbm/2d against bpm/rotational, per particle-step (no fix), on the same specimen."""
    s = runs.settings
    out = {"disks": runs.specimen(s.bpm_size).disks, "load_before": load_average()}
    for model in ("gbm/2d", "bpm/rotational"):
        ts = runs.get(s.bpm_size, model, "nofix")
        out[model] = {
            "bond_ns": 1e9 * median([t.per_particle_step("Bond") for t in ts]),
            "loop_ns": 1e9 * median([t.per_particle_step() for t in ts]),
        }
    out["bond_speedup"] = out["bpm/rotational"]["bond_ns"] / out["gbm/2d"]["bond_ns"]
    out["loop_speedup"] = out["bpm/rotational"]["loop_ns"] / out["gbm/2d"]["loop_ns"]
    out["load_after"] = load_average()
    return out


def parallel(runs: Runs) -> dict:
    """1 vs 2 ranks with the fix on (every 1 and every 10) and without; peak memory per rank."""
    s = runs.settings
    n = s.parallel_size
    load0 = load_average()
    for nprocs in (1, 2):
        runs.interleaved(n, "gbm/2d", s.parallel_variants, nprocs)
    eff = {}
    for v in s.parallel_variants:
        r1, r2 = runs.get(n, "gbm/2d", v, 1), runs.get(n, "gbm/2d", v, 2)
        t1, t2 = median([t.loop for t in r1]), median([t.loop for t in r2])
        b1, b2 = min(t.loop for t in r1), min(t.loop for t in r2)
        eff[v] = {
            "np1_s": t1,
            "np2_s": t2,
            "efficiency": t1 / (2.0 * t2),
            "efficiency_min": b1 / (2.0 * b2),  # fastest runs
            "cpu_use_np2": [t.cpu_use for t in r2],
        }
    memory = []
    for disks in s.memory_sizes:
        for nprocs in (1, 2):
            t = median_timing(runs.get(disks, "gbm/2d", "every1", nprocs))
            memory.append(
                {
                    "disks": runs.specimen(disks).disks,
                    "nprocs": nprocs,
                    "peak_rss_mb_per_rank": t.peak_rss_mb,
                    "lammps_mb_per_rank": t.lammps_mb,
                }
            )
    # a rank's memory = base + slope x (atoms it owns): fit on the serial runs, predict 2 ranks
    serial = [m for m in memory if m["nprocs"] == 1]
    (n_a, r_a), (n_b, r_b) = [(m["disks"], max(m["peak_rss_mb_per_rank"])) for m in serial]
    slope = (r_b - r_a) / (n_b - n_a)
    base = r_a - slope * n_a
    for m in memory:
        m["predicted_mb_per_rank"] = base + slope * m["disks"] / m["nprocs"]
    return {
        "disks": runs.specimen(n).disks,
        "load_before": load0,
        "load_after": load_average(),
        "efficiency": eff,
        "memory": memory,
        "memory_fit": {"base_mb": base, "kb_per_disk": 1024.0 * slope},
    }


SCHEME_FLAW_RATE = 4.0e-3  # fast enough to crack the small specimen in a short time


def _scheme_case(root: Path):
    from fracnet.specimen.flaws import Flaw
    from fracnet.specimen.params import SpecimenParams

    p = SpecimenParams(
        name="scheme_case",
        width=0.04,
        height=0.04,
        seed=21,
        box_margin=0.004,
        flaws=(Flaw(centre=(0.02, 0.02), length=0.01, angle=0.0),),
    )
    return cases.specimen(Path(root) / "specimens", "scheme_case", p)


def schemes(runs: Runs) -> dict:
    """``limited`` at the matrix step against ``explicit`` at the crack step of Eq. 19."""
    from fracnet.analysis.dumps import read_dump, read_thermo, rows

    s = runs.settings
    spec = _scheme_case(runs.root)
    dt = 5.0e-8
    load0 = load_average()
    variants = {
        "limited": "model paper scheme limited 0.5 dt auto 0.5",  # k from dt_cm (intact)
        "explicit": "model paper scheme explicit dt auto 0.5",  # k from dt_c (all channels)
        "implicit": "model mass",  # one backward-Euler solve per update
    }
    out: dict = {"disks": spec.disks, "steps": s.scheme_steps, "dt": dt}
    for name, kw in variants.items():
        fix = cases.fluid_fix(spec, 1, kw, rate=SCHEME_FLAW_RATE)
        outputs = (
            "compute breaks all gbm/breaks\ncompute pores all pore/local net\n"
            f"dump pores all local {s.scheme_steps} pores_{name}.dump c_pores[*]\n"
            "dump_modify pores format float %.17g\n"
            "thermo_style custom step f_net[1] f_net[4] f_net[6] f_net[11] c_breaks[1] "
            "f_net[16]\n"
            "thermo_modify format float %.17g\n"
        )
        deck = cases.mechanics_deck(
            spec,
            s.scheme_steps,
            fluid=fix,
            dt=dt,
            thermo=s.scheme_steps,
            outputs=outputs,
            warmup=0,
        )
        deck = deck.replace("\nrun ", f"\nlog log_{name}.lammps\nrun ", 1)
        ts = [
            time_lammps(deck, spec.path, name=f"scheme_{name}.in", timeout=7200)
            for _ in range(s.scheme_reps)
        ]
        th = read_thermo(spec.path / f"log_{name}.lammps")[-1]
        pores = rows(read_dump(spec.path / f"pores_{name}.dump")[-1])
        inj = pores[:, 6] == 1
        out[name] = {
            "loop_s": median([t.loop for t in ts]),
            "substeps_last_update": float(th["f_net[11]"][-1]),
            "cg_iterations_last_update": float(th["f_net[16]"][-1]),
            "broken_channels": float(th["f_net[6]"][-1]),
            "bond_breaks": float(th["c_breaks[1]"][-1]),
            "max_pressure_pa": float(th["f_net[4]"][-1]),
            "injection_pressure_pa": float(np.mean(pores[inj, 3])),
        }
    lim, exp = out["limited"], out["explicit"]
    out["time_ratio_explicit_over_limited"] = exp["loop_s"] / lim["loop_s"]
    out["time_ratio_implicit_over_limited"] = out["implicit"]["loop_s"] / lim["loop_s"]
    out["crack_difference"] = exp["bond_breaks"] - lim["bond_breaks"]
    out["injection_pressure_rel_difference"] = (
        lim["injection_pressure_pa"] - exp["injection_pressure_pa"]
    ) / exp["injection_pressure_pa"]
    out["load_before"], out["load_after"] = load0, load_average()
    return out


HYDRAULIC_FLUID = "model mass crack residual 2e-06 1.0"  # docs/hydraulics.md


def hydraulic(runs: Runs) -> dict:
    """A KGD-size coupled run against the DEM alone (target, bench/README.md: at most 1.5 x
    with the fluid every 10 steps and the predictor), the solver's iterations per update,
    the fix's cost."""
    from fracnet.analysis.dumps import read_thermo
    from fracnet.specimen.params import load_params

    s = runs.settings
    params = load_params(INPUTS / "lab" / "kgd_specimen.toml")
    if s.hydraulic_scale != 1.0:
        params = dataclasses.replace(
            params,
            width=params.width * s.hydraulic_scale,
            height=params.height * s.hydraulic_scale,
            flaws=tuple(
                dataclasses.replace(f, centre=tuple(c * s.hydraulic_scale for c in f.centre))
                for f in params.flaws
            ),
        )
    spec = cases.specimen(runs.root / "specimens", f"kgd_x{s.hydraulic_scale:g}", params)
    load0 = load_average()
    variants = {
        "dem": None,
        "mass_every1": f"every 1 {HYDRAULIC_FLUID}",
        "mass_every10": f"every 10 {HYDRAULIC_FLUID}",
        "mass_every20": f"every 20 {HYDRAULIC_FLUID}",
        "paper_every10": "every 10 model paper dt 1e-7",
    }
    timings: dict[str, list[RunTiming]] = {k: [] for k in variants}
    iters: dict[str, float] = {}

    def deck_of(name: str, steps: int) -> str:
        fluid_kw = variants[name]
        fluid = None
        outputs = ""
        if fluid_kw:
            fluid = cases.fluid_fix(spec, 1, "", rate=4.0e-6).replace(" every 1", "")
            fluid = f"{fluid} {fluid_kw}"
            outputs = (
                "thermo_style custom step f_net[4] f_net[11] f_net[16] f_net[17]\n"
                "thermo_modify format float %.10g\n"
            )
        deck = cases.mechanics_deck(
            spec,
            steps,
            fluid=fluid,
            thermo=max(1, steps // 5),  # sparse: the output is not what is timed
            outputs=outputs,
        )
        return deck.replace("\nrun ", f"\nlog log_{name}.lammps\nrun ", 1)

    for _ in range(s.reps):
        for name, fluid_kw in variants.items():
            deck = deck_of(name, s.hydraulic_steps)
            t = time_lammps(deck, spec.path, name=f"hyd_{name}.in", nprocs=1, timeout=7200)
            timings[name].append(t)
            if fluid_kw:
                th = read_thermo(spec.path / f"log_{name}.lammps")[-1]
                iters[name] = (
                    float(np.mean(th["f_net[16]"][1:])) if len(th["f_net[16]"]) > 1 else 0.0
                )
    # instructions (callgrind): the same ratios without the load of a shared machine (and
    # without the memory effects a wall time holds)
    instructions: dict[str, float] = {}
    if (
        s.hydraulic_instruction_steps
        and shutil.which("valgrind")
        and shutil.which("callgrind_annotate")
    ):
        for name in ("dem", "mass_every1", "mass_every10", "mass_every20"):
            instructions[name] = count_instructions(
                deck_of(name, s.hydraulic_instruction_steps), spec.path, f"cg_hyd_{name}.in"
            )
    med = {k: median([t.loop for t in v]) for k, v in timings.items()}
    mod = {k: median([t.sections.get("Modify", 0.0) for t in v]) for k, v in timings.items()}
    steps = timings["dem"][0].steps
    rows = {}
    for name in variants:
        every = int(name.rsplit("every", 1)[1]) if "every" in name else 1
        rows[name] = {
            "ms_per_step": _ms(med[name] / steps),
            "ratio_to_dem": med[name] / med["dem"],
            "cg_iterations_per_update": iters.get(name, 0.0),
            "fix_ms_per_step": _ms((mod[name] - mod["dem"]) / steps),
            "fix_ms_per_update_average": _ms(every * (mod[name] - mod["dem"]) / steps),
        }
        if name in instructions:
            rows[name]["instructions_ratio_to_dem"] = instructions[name] / instructions["dem"]
    return {
        "disks": spec.disks,
        "pores": spec.pores,
        "steps": steps,
        "fluid": HYDRAULIC_FLUID,
        "rows": rows,
        "target_every10_ratio": 1.5,
        "instruction_steps": s.hydraulic_instruction_steps if instructions else 0,
        "load_before": load0,
        "load_after": load_average(),
    }


def generation(runs: Runs) -> dict:
    """Specimen and pore-network generation of about ``generation_disks`` particles."""
    import tempfile

    from fracnet.bench.generation import bench_params
    from fracnet.specimen.build import generate, write_specimen

    s = runs.settings
    params = dataclasses.replace(bench_params(s.generation_disks), plots=False)
    load0 = load_average()
    stages: list[dict] = []

    def build():
        spec = generate(params)
        with tempfile.TemporaryDirectory() as tmp:
            write_specimen(spec, tmp)
        stages.append({k: round(v, 3) for k, v in spec.timings.items()})
        return spec

    times, spec = time_python(build, s.generation_reps)
    return {
        "disks": int(len(spec.r)),
        "pores": int(spec.network.network.n_pores),
        "seconds": times,
        "median_s": median(times),
        "stages_s": stages,
        "load_before": load0,
        "load_after": load_average(),
    }


def case_a(runs: Runs, full: bool) -> dict:
    """Time to solution of case A: the paper's 0.28 s of injection as the cases deck runs it
    (``cases.CASE_A_DT`` = 5e-8 s, fluid every 10 steps with ``cases.CASE_A_FLUID``), and
    with the mechanical step of 1e-7 s (also stable for these coefficients: half the steps).

    Measured over ``case_a_check_steps`` steps on 1 and 2 ranks (the DEM alone and with the
    fluid) and extrapolated to the 0.28 s, with the consolidation of the cases deck (20 000
    steps without fluid) at the DEM's step cost.  With ``full`` the whole run is made, as the
    cases deck runs it, on the faster rank count."""
    s = runs.settings
    spec = cases.case_a_specimen(runs.root / "specimens", s.case_a_scale)
    consolidation = s.case_a_consolidation
    load0 = load_average()
    configs = {  # name: (fluid every, mechanical dt)
        "dem": (None, cases.CASE_A_DT),
        "every10_dt5e-8": (10, cases.CASE_A_DT),
        "every10_dt1e-7": (10, 1.0e-7),
    }
    est = {}
    for _ in range(s.reps):  # rep by rep: a change of load hits every setting alike
        for name, (every, dt) in configs.items():
            for nprocs in s.case_a_nprocs:
                fluid = cases.fluid_fix(spec, every, cases.CASE_A_FLUID) if every else None
                deck = cases.mechanics_deck(spec, s.case_a_check_steps, fluid=fluid, dt=dt)
                t = time_lammps(deck, spec.path, nprocs=nprocs, name=f"caseA_{name}.in")
                est.setdefault(f"{name}_np{nprocs}", {"dt": dt, "runs": []})["runs"].append(
                    t.per_step
                )
    for e in est.values():
        e["s_per_step"] = median(e.pop("runs"))
    for key, e in est.items():
        if key.startswith("dem"):
            continue
        steps = int(round(s.case_a_time / e["dt"]))
        dem = est["dem_" + key.split("_")[-1]]["s_per_step"]
        e["steps"] = steps
        e["estimate_min"] = (e["s_per_step"] * steps + dem * consolidation) / 60.0
    dt = cases.CASE_A_DT
    total = int(round(s.case_a_time / dt))
    out = {
        "disks": spec.disks,
        "pores": spec.pores,
        "dt": dt,
        "fluid": cases.CASE_A_FLUID,
        "simulated_s": s.case_a_time,
        "steps": total,
        "consolidation_steps": consolidation,
        "measured_steps": s.case_a_check_steps,
        "estimates": est,
        "load_before": load0,
    }
    if full:
        nprocs = min(s.case_a_nprocs, key=lambda n: est[f"every10_dt5e-8_np{n}"]["s_per_step"])
        # consolidation without fluid, then the injection; damping last (it damps the
        # fluid and wall forces too, as in the cases deck)
        deck = cases.mechanics_deck(spec, total, dt=dt, warmup=consolidation)
        fix = cases.fluid_fix(spec, 10, cases.CASE_A_FLUID)
        deck = deck.replace(
            f"\nrun {total}\n",
            f"\nunfix damp\n{fix}\nfix damp all damping/cundall 0.7 0.7\n"
            "thermo_style custom step time f_net[1] f_net[4] f_net[6] cpuremain\n"
            f"thermo {max(1, total // 100)}\nrun {total}\n",
        )
        (wall,), t = time_python(
            lambda: time_lammps(deck, spec.path, nprocs=nprocs, name="caseA_full.in", timeout=86400)
        )
        out["full"] = {
            "every": 10,
            "nprocs": nprocs,
            "injection_loop_s": t.loop,
            "wall_s": wall,
            "minutes": wall / 60,
        }
    out["load_after"] = load_average()
    return out


def instructions(runs: Runs) -> dict:
    """Section 1's ratios in instructions (callgrind), serial, at ``instruction_size`` disks."""
    s = runs.settings
    spec = runs.specimen(s.instruction_size)
    load0 = load_average()  # recorded, though instruction counts do not depend on it
    rows = []
    for model in s.instruction_models:
        count = {}
        for v, every in VARIANTS.items():
            fluid = cases.fluid_fix(spec, every) if every else None
            deck = cases.mechanics_deck(spec, s.instruction_steps, model=model, fluid=fluid)
            name = f"cg_{model.replace('/', '_')}_{v}.in"
            count[v] = count_instructions(deck, spec.path, name)
        steps = s.instruction_steps + 10  # the warm-up run is counted too
        rows.append(
            {
                "model": model,
                "disks": spec.disks,
                "steps": steps,
                "nofix_per_step": count["nofix"] / steps,
                "every1_ratio": count["every1"] / count["nofix"],
                "every10_ratio": count["every10"] / count["nofix"],
                "fluid_update": (count["every1"] - count["nofix"]) / steps,
            }
        )
    return {"load_before": load0, "load_after": load_average(), "rows": rows}


def comm(runs: Runs) -> dict:
    """Counts of the fix's communication at 1, 2, 4 ranks and the model's predictions
    (bench/README.md, "Communication"); counts, not times: nothing here is timed."""
    from fracnet.bench import comm_model

    s = runs.settings
    load0 = load_average()
    counts = comm_model.measure(runs.root, s.comm_sizes, steps=s.comm_steps, kgd=s.comm_kgd)
    w = comm_model.workload_from(counts)
    m = comm_model.Machine()
    return {
        "counts": counts,
        "workload": dataclasses.asdict(w),
        "machine": dataclasses.asdict(m),
        "predictions": comm_model.predictions(w, m),
        "load_before": load0,
        "load_after": load_average(),
    }
