"""``make validate``: the virtual laboratory on specimen ensembles, the time-step and
quasi-static checks, permeability, and the generated report ``docs/validation.md``
(docs/lab.md).  Hydraulic fracture (KGD, Sneddon, toughness, breakdown) is validated by
``make validate-hydraulics`` (:mod:`fracnet.hydrofrac`, ``docs/hydraulics.md``).

::

    python -m fracnet.lab.validate [--quick] [--np 1] [--jobs 2] [--seeds 5]
                                   [--only STAGE ...] [--skip STAGE ...] [--out validate_out]
                                   [--report docs/validation.md] [--img docs/img/validation]
    python -m fracnet.lab.validate --resume ...         # go on after an interruption
    python -m fracnet.lab.validate --report-only [--out validate_out] [--report ...] [--img ...]

Stages (each timed; a failing stage is reported and makes the exit status non-zero; names
for ``--only`` / ``--skip``):

``specimens``
    the lab presets of ``inputs/lab/`` (``inputs/lab/quick/`` with ``--quick``) for every
    seed: UCS/tension columns, squares cut into Brazilian disks and into notched SCB half
    disks;
``timestep``
    the stable step dt_s = sqrt(m_min / k_max) of each material on each specimen kind, the
    step the laboratory runs at (``DT_FRACTION`` x dt_s) and the check 2 / omega_max;
``lab``
    UCS, direct tension, Brazilian and SCB on every specimen with Table 2 as published and
    with the calibrated material ``inputs/materials/lac_du_bonnet_calibrated.toml`` (and the
    set that keeps shear cracks, if present);
``convergence``
    the calibrated tests again at half the time step (full mode);
``quasistatic``
    the calibrated tests again at half the loading speed;
``elastic``
    bonds unbreakable, both readings of the smooth-joint stiffness factors;
``permeability``
    Eq. 25 and Darcy through ``fix pore/network`` on every UCS specimen;

then the report, figures and ``validation.json``.  ``lab``, ``convergence``, ``quasistatic``
and ``elastic`` share one pool of ``--jobs`` runs at a time (``--np`` ranks each; jobs x np
should be the cores), which prints every finished run with the elapsed and remaining time.

``--resume`` keeps the work directory: every laboratory run recorded there whose inputs
(test, material, settings, ranks, specimen and deck bytes) are unchanged is reused, so an
interrupted validation goes on where it stopped (the report's wall time is then that of
the resumed part; each run's own time is in its record).  ``--report-only`` runs nothing:
it re-renders the report and its figures from
``OUT/validation.json`` and the run files under ``OUT`` (also after ``OUT`` was moved or
copied: the recorded paths are rebased onto it).

Every number of the report comes from this run (or, for the calibration search, from the
record ``lac_du_bonnet_calibrated.json`` written by ``fracnet calibrate``).
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import os
import platform
import resource
import shutil
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fracnet.lab import TEMPLATE_DIR
from fracnet.lab.plan import LAB_TESTS, POOLED, STAGES
from fracnet.lammps_log import read_log
from fracnet.materials import CALIBRATED, CALIBRATED_SHEAR, DEFAULT_MATERIAL, load_material
from fracnet.repo import REPO_ROOT, git_commit
from fracnet.specimen.timestep import DT_FRACTION


@dataclasses.dataclass(frozen=True)
class Plan:
    """Sizes, seeds, rates and durations of one validation mode."""

    name: str
    specimens: dict  # kind -> preset (relative to inputs/lab)
    seeds: tuple[int, ...]
    platens: dict  # test -> speed of each platen / grip / roller (m/s)
    dt_fraction: float
    perm_steps: int
    dt_check: bool

    def with_seeds(self, n: int) -> Plan:
        if n < 1:
            raise ValueError(f"seeds: need at least 1, got {n}")
        return dataclasses.replace(self, seeds=tuple(range(n)))


FULL = Plan(
    name="full",
    specimens={
        "ucs": "ucs_specimen.toml",
        "brazilian": "brazilian_specimen.toml",
        "scb": "scb_specimen.toml",
    },
    seeds=(0, 1, 2, 3, 4),
    platens={"ucs": 0.05, "tension": 0.01, "brazilian": 0.02, "scb": 0.01},
    dt_fraction=DT_FRACTION,
    perm_steps=16000,
    dt_check=True,
)
QUICK = Plan(
    name="quick",
    specimens={
        "ucs": "quick/ucs_specimen.toml",
        "brazilian": "quick/brazilian_specimen.toml",
        "scb": "quick/scb_specimen.toml",
    },
    seeds=(0, 1),
    platens={"ucs": 0.1, "tension": 0.02, "brazilian": 0.04, "scb": 0.02},
    dt_fraction=DT_FRACTION,
    perm_steps=4000,
    dt_check=True,
)


class Validation:
    """Runs the stages, keeps the results and the timings."""

    def __init__(
        self,
        plan: Plan,
        out: Path,
        nprocs: int = 1,
        jobs: int = 2,
        stages: tuple[str, ...] = STAGES,
        log=print,
    ):
        self.plan = plan
        self.out = out
        self.nprocs = nprocs
        self.jobs = jobs
        self.stages = tuple(stages)
        self.log = log
        self.results: dict = {
            "plan": dataclasses.asdict(plan),
            "stages": {},
            "runs": {},
            "stages_selected": list(self.stages),
            "ranks_per_run": nprocs,
            "jobs": jobs,
        }
        self.failures: list[str] = []
        self.ensembles: dict[str, list[dict]] = {}  # kind -> per-seed summaries
        self.table2 = load_material(DEFAULT_MATERIAL)
        self.calibrated = load_material(CALIBRATED)
        self.materials = {"table2": self.table2, "calibrated": self.calibrated}
        if CALIBRATED_SHEAR.is_file():
            self.materials["shear"] = load_material(CALIBRATED_SHEAR)
        self.t0 = time.perf_counter()

    # ------------------------------------------------------------------ helpers
    def stage(self, name: str, func) -> None:
        t0 = time.perf_counter()
        k = self.stages.index(name) + 1 if name in self.stages else 0
        self.log(
            f"== [{k}/{len(self.stages)}] {name} (elapsed {(t0 - self.t0) / 60:.1f} min)",
        )
        try:
            func()
            status = "ok"
        except Exception as exc:  # report and continue: the report says what failed
            status = f"FAILED: {type(exc).__name__}: {exc}".splitlines()[0][:300]
            self.failures.append(f"{name}: {status}")
            self.log(traceback.format_exc())
        wall = time.perf_counter() - t0
        self.results["stages"][name] = {"status": status, "wall_time": wall}
        self.log(f"   {name}: {status} ({wall:.0f} s)")

    def _record_run(self, key: str, run, extra: dict | None = None) -> None:
        self._record(key, run.test, run.directory, run.wall_time, run.nprocs, extra)

    def _record(
        self,
        key: str,
        test: str,
        directory: Path,
        wall_time: float,
        nprocs: int,
        extra: dict | None = None,
    ) -> None:
        """Command, steps, wall time and the lost-atom/bond warnings of a run."""
        directory = Path(directory)
        cmd_file = directory / "command.txt"
        cmd = cmd_file.read_text().splitlines()[-1] if cmd_file.is_file() else ""
        steps = None
        lost_atoms = lost_bonds = 0
        if (directory / "log.lammps").is_file():
            log = read_log(directory / "log.lammps")
            steps = sum(lp.steps for lp in log.loops) if log.loops else None
            lost_atoms = sum(w.startswith("WARNING: Lost atoms") for w in log.warnings)
            lost_bonds = sum(w.startswith("WARNING: Bond atoms missing") for w in log.warnings)
        self.results["runs"][key] = {
            "test": test,
            "directory": str(directory),
            "wall_time": wall_time,
            "nprocs": nprocs,
            "steps": steps,
            "lost_atom_warnings": lost_atoms,
            "lost_bond_warnings": lost_bonds,
            "command": cmd,
            **(extra or {}),
        }

    def settings(self, test: str, **kw):
        """Settings of ``test`` in this plan (speed, time-step fraction), overridden by kw."""
        from fracnet.lab.runner import LabSettings

        base = {"platen": self.plan.platens[test], "dt_fraction": self.plan.dt_fraction}
        base.update(kw)
        return LabSettings.for_test(test, **base)

    def lab_specimens(self, tests=LAB_TESTS) -> dict[str, list[dict]]:
        kinds = {"ucs": "ucs", "tension": "ucs", "brazilian": "disk", "scb": "scb"}
        return {t: self.ensembles[kinds[t]] for t in tests}

    # ------------------------------------------------------------------ stages
    def make_specimens(self) -> None:
        from fracnet.lab.ensemble import cut_specimens, make_specimens

        p = self.plan
        info = {}
        root = self.out / "specimens"
        for kind, preset in p.specimens.items():
            per = make_specimens(
                TEMPLATE_DIR / preset,
                p.seeds,
                root / kind,
                self.jobs * self.nprocs,
                self.log,
                plots=kind == "ucs",
            )
            self.ensembles[kind] = per
            info[kind] = _ensemble_info(preset, per)
        # the cuts go beside their parents (the SCB squares live in specimens/scb); an SCB
        # square gives two half disks, s<seed> and s<seed>b
        for kind, parent, cut in (("disk", "brazilian", "disk"), ("scb", "scb", "scb")):
            parents = self.ensembles[parent]
            per = cut_specimens(parents, root / f"{kind}_cut", cut)
            by_seed = {par["seed"]: par for par in parents}
            for q in per:
                q["parent_particles"] = by_seed[q["seed"]]["particles"]
            self.ensembles[kind] = per
            info[kind] = _ensemble_info(p.specimens[parent] + f" (cut: fracnet lab {cut})", per)
        self.results["specimens"] = info
        self.results["settings"] = {t: dataclasses.asdict(self.settings(t)) for t in LAB_TESTS}

    def timestep(self) -> None:
        """dt_s, the step used and 2 / omega_max for every material and specimen kind."""
        from fracnet.specimen.timestep import critical_step, lab_time_step

        out = {}
        for tag, mat in self.materials.items():
            for kind in ("ucs", "disk", "scb"):
                d = self.ensembles[kind][0]["directory"]
                dt, s = lab_time_step(mat, d, self.plan.dt_fraction)
                crit = critical_step(mat, d)
                out.setdefault(tag, {})[kind] = {
                    "seed": self.ensembles[kind][0]["seed"],
                    "dt_stable": s.dt,
                    "mass_min": s.mass_min,
                    "stiffness_max": s.stiffness_max,
                    "radius_min": s.radius_min,
                    "fraction": self.plan.dt_fraction,
                    "dt": dt,
                    "critical": crit,
                    "critical_over_stable": crit / s.dt,
                    "dt_over_critical": dt / crit,
                }
                self.log(
                    f"   {tag} {kind}: dt_s {s.dt:.3e} s, dt {dt:.3e} s "
                    f"({self.plan.dt_fraction} dt_s), 2/omega_max {crit:.3e} s "
                    f"(dt = {dt / crit:.2f} of it)"
                )
        self.results["timestep"] = out

    def pooled_jobs(self) -> list:
        """The jobs of the selected pooled stages."""
        from fracnet.lab.ensemble import ensemble_jobs

        root = self.out / "runs"
        p = self.plan
        jobs = []
        groups = {}
        if "lab" in self.stages:
            for tag, mat in self.materials.items():
                st = {t: self.settings(t) for t in LAB_TESTS}
                groups[tag] = ensemble_jobs(
                    tag, mat, self.lab_specimens(), st, root, self.nprocs, label=tag
                )
        if "convergence" in self.stages and p.dt_check:
            st = {t: self.settings(t, dt_fraction=0.5 * p.dt_fraction) for t in LAB_TESTS}
            groups["calibrated_half_dt"] = ensemble_jobs(
                "calibrated_half_dt",
                self.calibrated,
                self.lab_specimens(),
                st,
                root,
                self.nprocs,
                label="calibrated, dt/2",
            )
        if "quasistatic" in self.stages:
            st = {t: self.settings(t, platen=0.5 * p.platens[t]) for t in LAB_TESTS}
            groups["calibrated_half_rate"] = ensemble_jobs(
                "calibrated_half_rate",
                self.calibrated,
                self.lab_specimens(),
                st,
                root,
                self.nprocs,
                label="calibrated, half speed",
            )
        if "elastic" in self.stages:
            for tag in ("table2", "calibrated"):
                for ref in ("pb", "linear"):
                    st = {
                        "ucs": self.settings(
                            "ucs", breaking=False, max_strain=4e-4, sj_reference=ref
                        )
                    }
                    key = f"{tag}_elastic_{ref}"
                    groups[key] = ensemble_jobs(
                        key,
                        self.materials[tag],
                        {"ucs": self.ensembles["ucs"]},
                        st,
                        root,
                        self.nprocs,
                        label=f"{tag} elastic {ref}",
                    )
        for g in groups.values():
            jobs.extend(g)
        self.results["groups"] = {k: [j.key for j in g] for k, g in groups.items()}
        return jobs

    def pooled(self) -> None:
        """Every run of the selected laboratory stages, ``jobs`` at a time."""
        from fracnet.lab.ensemble import ensemble_values, run_jobs

        jobs = self.pooled_jobs()
        self.log(
            f"   {len(jobs)} runs on {self.jobs} worker(s) x {self.nprocs} rank(s): "
            + ", ".join(f"{k} ({len(v)})" for k, v in self.results["groups"].items())
        )
        results = run_jobs(jobs, self.jobs, stage="lab", log=self.log)
        ens = {}
        for tag in self.results["groups"]:
            ens[tag] = ensemble_values(results, tag)
        for key, r in results.items():
            self._record(
                key,
                r.meta["test"],
                Path(r.directory),
                r.wall_time,
                r.nprocs,
                {
                    "tag": r.meta["tag"],
                    "seed": r.meta["seed"],
                    "error": r.error,
                    "result": r.result,
                },
            )
        self.results["ensembles"] = ens
        failed = [k for e in ens.values() for k in e["failed"]]
        self.results["moduli"] = {tag: _moduli(ens[tag]) for tag in self.materials if tag in ens}
        (self.out / "moduli.json").write_text(
            json.dumps(self.results["moduli"], indent=1, default=float) + "\n"
        )
        if failed:
            raise RuntimeError(f"{len(failed)} runs failed: {', '.join(failed[:5])}")

    def permeability(self) -> None:
        from concurrent.futures import ThreadPoolExecutor

        from fracnet.lab.ensemble import summary
        from fracnet.lab.flow import analyse_permeability
        from fracnet.lab.runner import run_deck

        mat = self.calibrated
        pin = 1.0e6

        def one(sp):
            spec = Path(sp["directory"])
            key = f"permeability/s{sp['seed']}"
            run = run_deck(
                "permeability",
                spec,
                self.out / "runs" / "permeability" / f"s{sp['seed']}",
                mat,
                {"inlet": "left", "outlet": "right", "pin": pin, "steps": self.plan.perm_steps},
                nprocs=self.nprocs,
            )
            res = analyse_permeability(
                run.directory,
                spec / "network.txt",
                sp["width"] * sp["height"],
                "left",
                "right",
                pin,
                mat.hydraulic.viscosity,
            )
            return key, run, res

        per = []
        with ThreadPoolExecutor(max_workers=self.jobs) as pool:
            for key, run, res in pool.map(one, self.ensembles["ucs"]):
                self._record_run(key, run, {"material": mat.name})
                d = res.to_dict()
                per.append(d)
                self.log(
                    f"   {key}: Eq. 25 {res.eq25:.3e} m^2, Darcy {res.darcy_fix:.3e} m^2 "
                    f"(solve {res.darcy_solve:.3e}), ratio {res.ratio:.2f} ({run.wall_time:.0f} s)"
                )
        keys = (
            "eq25",
            "darcy_fix",
            "darcy_solve",
            "ratio",
            "flux_mismatch",
            "affine",
            "length_factor",
            "mean_aperture",
            "mean_length",
            "channels",
        )
        self.results["permeability"] = {
            "per_seed": per,
            "stats": {k: summary([d.get(k) for d in per]) for k in keys},
            "pressure_drop": pin,
            "flow_time": per[0]["flow_time"] if per else None,
        }

    # ------------------------------------------------------------------ all
    def run(self) -> None:
        if "specimens" not in self.stages:
            raise ValueError("stages: 'specimens' is needed by every other stage")
        self.stage("specimens", self.make_specimens)
        if "ucs" not in self.ensembles:
            return
        if "timestep" in self.stages:
            self.stage("timestep", self.timestep)
        if any(s in self.stages for s in POOLED):
            name = next(s for s in self.stages if s in POOLED)
            self.stage(name, self.pooled)
            for s in POOLED:
                if s in self.stages and s != name:
                    self.results["stages"][s] = {
                        "status": f"ok (pooled with {name})",
                        "wall_time": 0.0,
                    }
        if "permeability" in self.stages:
            self.stage("permeability", self.permeability)


def _ensemble_info(preset: str, per: list[dict]) -> dict:
    """Preset, seeds and the mean counts of an ensemble of specimens."""
    import numpy as np

    def mean(k):
        vals = [p[k] for p in per if p.get(k) is not None]
        return float(np.mean(vals)) if vals else None

    out = {
        "preset": preset if preset.startswith("inputs/") else f"inputs/lab/{preset}",
        "seeds": [p.get("name", p["seed"]) for p in per],
        "per_seed": per,
        "particles": mean("particles"),
        "bonds": mean("bonds"),
        "grain_boundary_bonds": mean("grain_boundary_bonds") or mean("joints"),
        "porosity": mean("porosity"),
        "radius_mean": mean("radius_mean"),
    }
    for k in ("width", "height", "diameter", "radius", "notch", "span", "geometry_factor"):
        if per and k in per[0]:
            out[k] = mean(k)
    return out


def _moduli(ens: dict) -> dict:
    """Secant and intact moduli of an ensemble, with E' = E / (1 - nu^2) of each."""
    st = ens["stats"]

    def m(k):
        return st.get(k, {}).get("mean")

    out = {}
    for k in ("E", "nu", "E_intact", "nu_intact", "E_prime_intact"):
        s = st.get(k, {})
        out[k] = s.get("mean")
        out[k + "_sd"] = s.get("sd")
        out[k + "_n"] = s.get("n")
    if m("E") and m("nu") is not None:
        out["E_prime_secant"] = m("E") / (1 - m("nu") ** 2)
    out["note"] = (
        "E_intact, nu_intact: tangent over 2-15 % of the UCS peak (before damage); E_prime_intact"
        " = E/(1-nu^2) of each specimen's intact values, the modulus for fracture-mechanics "
        "closed forms; E, nu: secant to half the peak (the paper's, damage included)."
    )
    return out


def machine() -> dict:
    """Cores, CPU model, OS, Python, date of this run."""
    from fracnet.run import cpu_model

    model = cpu_model() or platform.processor() or "unknown"
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {
        "cores": os.cpu_count(),
        "cpu": model,
        "os": platform.platform(),
        "python": platform.python_version(),
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "commit": str(git_commit()),
        "load_average_start": load,
    }


def lammps_version(out: Path) -> str:
    for log in sorted(out.glob("runs/**/log.lammps")):
        version = read_log(log).version
        if version:
            return version
    return "unknown"


def select_stages(only=None, skip=()) -> tuple[str, ...]:
    """The stages to run, in order: ``only`` (plus ``specimens``, which every other stage
    needs) minus ``skip``."""
    for name in (*(only or ()), *skip):
        if name not in STAGES:
            raise ValueError(f"stage: unknown stage {name!r} (known: {', '.join(STAGES)})")
    if "specimens" in skip:
        raise ValueError("stage: 'specimens' cannot be skipped (every stage needs it)")
    return tuple(
        s for s in STAGES if (only is None or s in only or s == "specimens") and s not in skip
    )


def recorded_out(results: dict) -> str:
    """The ``--out`` of the run that wrote ``results``: recorded, or (older files) read from
    its command line, else the default."""
    if results.get("out"):
        return str(results["out"])
    out = "validate_out"
    words = str(results.get("argv", "")).split()
    for k, word in enumerate(words):
        if word == "--out" and k + 1 < len(words):
            out = words[k + 1]
        elif word.startswith("--out="):
            out = word.split("=", 1)[1]
    return out


def rebase_paths(value: Any, old: Path, new: Path) -> Any:
    """``value`` (the results, recursively) with every string that is a path inside ``old``
    moved inside ``new``; other strings (command lines among them) unchanged."""
    if isinstance(value, dict):
        return {k: rebase_paths(v, old, new) for k, v in value.items()}
    if isinstance(value, list):
        return [rebase_paths(v, old, new) for v in value]
    if isinstance(value, str) and value:
        parts = Path(value).parts
        if parts[: len(old.parts)] == old.parts:
            return str(new.joinpath(*parts[len(old.parts) :]))
    return value


def report_only(
    out: Path, report: Path, img: Path, error: Callable[[str], Any] | None = None
) -> int:
    """Re-render ``report`` and the figures in ``img`` from ``out/validation.json`` and the
    run files under ``out``; nothing is run and nothing under ``out`` is changed."""
    from fracnet.lab.report import write_report

    path = out / "validation.json"
    if not path.is_file():
        message = f"--report-only: {path} does not exist (run the validation first)"
        if error is not None:
            error(message)
        raise ValueError(message)
    results = json.loads(path.read_text())
    old = Path(recorded_out(results))
    if old.parts and old != out:  # (an --out of "." has no prefix to recognise paths by)
        results = rebase_paths(results, old, out)
    write_report(results, report, img, out)
    print(f"validation report re-rendered from {path}: {report}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m fracnet.lab.validate",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--quick", action="store_true", help="small specimens, fast rates")
    parser.add_argument("--np", type=int, default=1, help="MPI ranks per run (default 1)")
    parser.add_argument(
        "--jobs", type=int, default=None, help="runs at a time (default: the cores / --np)"
    )
    parser.add_argument("--seeds", type=int, default=None, help="specimens per ensemble")
    parser.add_argument(
        "--only",
        nargs="+",
        choices=STAGES,
        default=None,
        metavar="STAGE",
        help=f"run only these stages (and 'specimens'): {', '.join(STAGES)}",
    )
    parser.add_argument(
        "--skip", nargs="+", choices=STAGES, default=(), metavar="STAGE", help="skip these stages"
    )
    parser.add_argument("--out", type=Path, default=Path("validate_out"))
    parser.add_argument("--report", type=Path, default=REPO_ROOT / "docs" / "validation.md")
    parser.add_argument("--img", type=Path, default=REPO_ROOT / "docs" / "img" / "validation")
    parser.add_argument(
        "--resume",
        action="store_true",
        help="keep OUT: every run recorded there with the same inputs is reused, not rerun",
    )
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="run nothing: re-render the report from OUT/validation.json and the runs under OUT",
    )
    args = parser.parse_args(argv)
    from fracnet.lab.report import write_report

    if args.report_only:
        given = [
            name
            for name, is_set in (
                ("--quick", args.quick),
                ("--seeds", args.seeds is not None),
                ("--only", args.only is not None),
                ("--skip", bool(args.skip)),
                ("--resume", args.resume),
            )
            if is_set
        ]
        if given:
            parser.error(f"--report-only runs nothing: {', '.join(given)} would not apply")
        return report_only(args.out, args.report, args.img, parser.error)
    if args.np < 1:
        raise ValueError(f"--np: must be >= 1, got {args.np}")
    jobs = args.jobs or max(1, (os.cpu_count() or 1) // args.np)
    if jobs < 1:
        raise ValueError(f"--jobs: must be >= 1, got {jobs}")
    plan = QUICK if args.quick else FULL
    if args.seeds is not None:
        plan = plan.with_seeds(args.seeds)
    stages = select_stages(args.only, args.skip)
    if args.out.exists() and not args.resume:
        shutil.rmtree(args.out)
    args.out.mkdir(parents=True, exist_ok=True)
    # QUICK and full share the directory names of their specimens: resume only the same plan
    mode = args.out / "plan.txt"
    if args.resume and mode.is_file() and mode.read_text().strip() != plan.name:
        raise ValueError(
            f"--resume: {args.out} holds a {mode.read_text().strip()} validation, this is "
            f"{plan.name}: use another --out or run without --resume"
        )
    mode.write_text(plan.name + "\n")
    t0 = time.perf_counter()
    v = Validation(plan, args.out, args.np, jobs, stages)
    v.results["machine"] = machine()
    v.results["command"] = "make validate" + (" QUICK=1" if args.quick else "")
    v.results["argv"] = " ".join(["python -m fracnet.lab.validate", *(argv or sys.argv[1:])])
    v.results["out"] = str(args.out)  # what --report-only rebases the run paths from
    print(
        f"validation ({plan.name}): stages {', '.join(stages)}; {len(plan.seeds)} specimens per "
        f"ensemble; {jobs} run(s) at a time x {args.np} rank(s)"
    )
    v.run()
    v.results["wall_time"] = time.perf_counter() - t0
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    me = resource.getrusage(resource.RUSAGE_SELF)
    v.results["cpu_time"] = {
        "children": ru.ru_utime + ru.ru_stime,
        "self": me.ru_utime + me.ru_stime,
    }
    v.results["machine"]["lammps"] = lammps_version(args.out)
    v.results["machine"]["load_average_end"] = os.getloadavg()
    v.results["failures"] = v.failures
    (args.out / "validation.json").write_text(json.dumps(v.results, indent=1, default=str) + "\n")
    try:
        write_report(v.results, args.report, args.img, args.out)
    except Exception:
        traceback.print_exc()
        v.failures.append("report: could not be written")
    print(f"validation ({plan.name}) finished in {v.results['wall_time']:.0f} s: {args.report}")
    for f in v.failures:
        print(f"  FAILED {f}")
    return 1 if v.failures else 0


if __name__ == "__main__":
    from fracnet.run import show_progress

    show_progress()  # make validate: hours of LAMMPS runs
    sys.exit(main())
