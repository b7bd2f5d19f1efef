"""``make validate``: the virtual laboratory on specimen ensembles, the time-step and
quasi-static checks, permeability, KGD, and the generated report ``docs/validation.md``
(docs/lab.md).

::

    python -m fracnet.lab.validate [--quick] [--np 1] [--jobs 2] [--seeds 5]
                                   [--only STAGE ...] [--skip STAGE ...] [--out validate_out]
                                   [--report docs/validation.md] [--img docs/img/validation]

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
``kgd``
    the KGD injection runs (:func:`kgd_stage`; the hydraulics work replaces them);

then the report, figures and ``validation.json``.  ``lab``, ``convergence``, ``quasistatic``
and ``elastic`` share one pool of ``--jobs`` runs at a time (``--np`` ranks each; jobs x np
should be the cores), which prints every finished run with the elapsed and remaining time.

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
from pathlib import Path

from fracnet.lab import TEMPLATE_DIR
from fracnet.lab.plan import (
    KGD_CONFINEMENT,
    KGD_FLUID_EVERY,
    KGD_LINK_RADII,
    KGD_VARIANTS,
    LAB_TESTS,
    POOLED,
    STAGES,
)
from fracnet.lab.timestep import DT_FRACTION
from fracnet.lammps_log import first_error, read_log
from fracnet.materials import CALIBRATED, CALIBRATED_SHEAR, DEFAULT_MATERIAL, load_material
from fracnet.paper import K_IC, TARGETS
from fracnet.repo import DECK_CWD, REPO_ROOT, git_commit


@dataclasses.dataclass(frozen=True)
class Plan:
    """Sizes, seeds, rates and durations of one validation mode."""

    name: str
    specimens: dict  # kind -> preset (relative to inputs/lab)
    seeds: tuple[int, ...]
    platens: dict  # test -> speed of each platen / grip / roller (m/s)
    dt_fraction: float
    perm_steps: int
    kgd_tinject: float
    kgd_edge: float
    kgd_density_scale: float
    kgd_dt: float
    dt_check: bool
    mass_check: bool
    kgd_vc_tinject: float = 0.1  # injection time of the volume_change runs (every step: costly)
    kgd_probe_specimen: str = "kgd"  # where the unstable (probe) KGD run is tried
    kgd_specimens: dict = dataclasses.field(default_factory=dict)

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
    kgd_specimens={"kgd": "kgd_specimen.toml", "kgd_small": "quick/kgd_specimen.toml"},
    seeds=(0, 1, 2, 3, 4),
    platens={"ucs": 0.05, "tension": 0.01, "brazilian": 0.02, "scb": 0.01},
    dt_fraction=DT_FRACTION,
    perm_steps=16000,
    kgd_tinject=0.3,
    kgd_vc_tinject=0.3,
    kgd_probe_specimen="kgd_small",
    kgd_edge=0.02,
    kgd_density_scale=100.0,
    kgd_dt=1.0e-6,
    dt_check=True,
    mass_check=True,
)
QUICK = Plan(
    name="quick",
    specimens={
        "ucs": "quick/ucs_specimen.toml",
        "brazilian": "quick/brazilian_specimen.toml",
        "scb": "quick/scb_specimen.toml",
    },
    kgd_specimens={"kgd": "quick/kgd_specimen.toml"},
    seeds=(0, 1),
    platens={"ucs": 0.1, "tension": 0.02, "brazilian": 0.04, "scb": 0.02},
    dt_fraction=DT_FRACTION,
    perm_steps=4000,
    kgd_tinject=0.1,
    kgd_vc_tinject=0.1,
    kgd_edge=0.01,
    kgd_density_scale=100.0,
    kgd_dt=1.0e-6,
    dt_check=True,
    mass_check=False,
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
        self.specimens: dict[str, Path] = {}  # single specimens (KGD stage)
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
        for u in self.ensembles["ucs"]:
            if u["seed"] == p.seeds[0]:
                self.specimens["ucs"] = Path(u["directory"])
        self.results["settings"] = {t: dataclasses.asdict(self.settings(t)) for t in LAB_TESTS}

    def timestep(self) -> None:
        """dt_s, the step used and 2 / omega_max for every material and specimen kind."""
        from fracnet.lab.timestep import critical_step, lab_time_step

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

    def _kgd_run(
        self,
        key: str,
        spec_key: str,
        density_scale: float,
        dt: float,
        tinject: float,
        edge: float,
        volume_change: str = "no",
        expansion: float | None = None,
        probe: bool = False,
    ) -> None:
        from fracnet.lab.flow import HISTORY, analyse_kgd, probe_history
        from fracnet.lab.runner import run_deck

        spec = self.specimens[spec_key]
        par = json.loads((spec / "specimen.json").read_text())
        flaw = par["flaws"][0]
        mat = self.calibrated
        Q0 = 4.0e-6
        fluid_every = KGD_FLUID_EVERY[volume_change]
        # the two fluid models of fix pore/network: Eq. 12 as published, or the mass-conserving
        # one (fluid volume per pore, cavitation, implicit pressure)
        fluidx = "model paper" if volume_change == "no" else "model mass scheme implicit"
        if expansion is not None:
            fluidx += f" expansion {expansion:g}"
        info = {
            "volume_change": volume_change,
            "fluid_every": fluid_every,
            "expansion": expansion if expansion is not None else mat.hydraulic.expansion,
            "bulk_modulus": mat.hydraulic.bulk_modulus,
            "tinject": tinject,
            "specimen": spec_key,
        }
        t0 = time.perf_counter()
        try:
            run = run_deck(
                "kgd",
                spec,
                self.out / "runs" / key,
                mat,
                {
                    "Q": Q0,
                    "dt": dt,
                    "tinject": tinject,
                    "edge": edge,
                    "consol": int(round(5.0e-3 / dt)),
                    "chunk": int(round(2.0e-3 / dt)),
                    "every": int(round(5.0e-4 / dt)),
                    "confine": KGD_CONFINEMENT,
                    "fevery": fluid_every,
                    "fluidx": fluidx,
                },
                nprocs=self.nprocs,
                density_scale=density_scale,
            )
        except RuntimeError as exc:
            if not probe:
                raise
            directory = self.out / "runs" / key
            self._record(
                key,
                "kgd",
                directory,
                time.perf_counter() - t0,
                self.nprocs,
                {**info, "failed": True},
            )
            d = probe_history(directory / HISTORY)
            d.update(info, error=lammps_error_text(str(exc)))
            self.results.setdefault("kgd_probe", {})[key] = d
            self.log(f"   {key}: stopped as expected: {d['error']}")
            return
        self._record_run(key, run, {"material": mat.name, "density_scale": density_scale, **info})
        if probe:
            d = probe_history(run.directory / HISTORY)
            d.update(info, error=None)
            self.results.setdefault("kgd_probe", {})[key] = d
            self.log(f"   {key}: ran to {d['t_reached']:.4g} s without an error")
            return
        # the closed forms get the intact (tangent) moduli of the calibrated ensemble
        mod = self.results.get("moduli", {}).get("calibrated", {})
        E, nu = mod.get("E_intact") or TARGETS["E"][0], mod.get("nu_intact") or TARGETS["nu"][0]
        r = analyse_kgd(
            run.directory,
            flaw["centre"],
            flaw["length"],
            flaw["angle"],
            E,
            nu,
            mat.hydraulic.viscosity,
            Q0,
            K_IC,
            link_length=KGD_LINK_RADII * par["particles"]["radius_mean"],
        )
        d = r.to_dict()
        d.update({"E": E, "nu": nu, "Q0": Q0, "K_IC": K_IC, "mu": mat.hydraulic.viscosity})
        d.update(info)
        d.update(
            {
                "density_scale": density_scale,
                "dt": dt,
                "link_radii": KGD_LINK_RADII,
                "flaw_length": flaw["length"],
                "confinement": KGD_CONFINEMENT,
                "wall_time": run.wall_time,
            }
        )
        self.results.setdefault("kgd", {})[key] = d
        self.log(
            f"   {key}: l_end {r.l_end:.4f} m at {r.t_end:.4f} s, exponent {r.exponent:.2f}, "
            f"l/l_M {r.ratio_m:.2f}, l/l_K {r.ratio_k:.2f}, opening/injected "
            f"{r.opening_fraction:.3g} ({run.wall_time:.0f} s)"
        )

    def kgd(self) -> None:
        p = self.plan
        for v in KGD_VARIANTS:
            tinject = p.kgd_tinject if v.volume_change == "no" else p.kgd_vc_tinject
            if v.probe:
                before = self.results.get("kgd", {})
                t_break = [
                    r["breakdown_time"] for r in before.values() if r.get("volume_change") == "yes"
                ]
                if t_break and t_break[-1]:
                    tinject = min(tinject, v.probe_factor * t_break[-1])
            self._kgd_run(
                v.key,
                p.kgd_probe_specimen if v.probe else "kgd",
                p.kgd_density_scale,
                p.kgd_dt,
                tinject,
                p.kgd_edge,
                v.volume_change,
                v.expansion,
                v.probe,
            )

    def kgd_mass_check(self) -> None:
        for ds, dt in ((1.0, 1.0e-7), (100.0, 1.0e-6)):
            self._kgd_run(f"kgd_small_mass{ds:g}", "kgd_small", ds, dt, 0.1, 0.01)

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
        if "kgd" in self.stages:
            self.stage("kgd", lambda: kgd_stage(self))


def kgd_stage(v: Validation) -> None:
    """The KGD stage: its specimens, the injection runs of :data:`KGD_VARIANTS` and, in full
    mode, the mass-scaling pair.  One callable so that the hydraulics work can replace it."""
    from fracnet.specimen.build import generate, write_specimen
    from fracnet.specimen.params import load_params

    info = v.results.setdefault("specimens", {})
    for key, preset in v.plan.kgd_specimens.items():
        path = TEMPLATE_DIR / preset
        t0 = time.perf_counter()
        spec = generate(load_params(path))
        d = v.out / "specimens" / key
        write_specimen(spec, d, plots=False)
        s = spec.summary
        info[key] = {
            "preset": str(path.relative_to(DECK_CWD)),
            "width": spec.params.width,
            "height": spec.params.height,
            "particles": s["particles"]["count"],
            "porosity": s["particles"]["porosity"],
            "bonds": s["bonds"]["bonds"],
            "grain_boundary_bonds": s["bonds"]["by_type"]["5"],
            "flaws": len(spec.params.flaws),
            "radius_mean": s["particles"]["radius_mean"],
            "wall_time": time.perf_counter() - t0,
        }
        v.specimens[key] = d
    v.kgd()
    if v.plan.mass_check and "kgd_small" in v.specimens:
        v.kgd_mass_check()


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


def lammps_error_text(message: str) -> str:
    """The ``ERROR: ...`` part of a failed run's message (without the source location)."""
    text = first_error(message) or (message.splitlines() or [""])[0]
    text = text[max(text.find("ERROR"), 0) :]
    return text.split(" (/")[0].split(" (src/")[0].strip()[:300]


def machine() -> dict:
    """Cores, CPU model, OS, Python, date of this run."""
    model = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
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
    args = parser.parse_args(argv)
    from fracnet.lab.report import write_report

    if args.np < 1:
        raise ValueError(f"--np: must be >= 1, got {args.np}")
    jobs = args.jobs or max(1, (os.cpu_count() or 1) // args.np)
    if jobs < 1:
        raise ValueError(f"--jobs: must be >= 1, got {jobs}")
    plan = QUICK if args.quick else FULL
    if args.seeds is not None:
        plan = plan.with_seeds(args.seeds)
    stages = select_stages(args.only, args.skip)
    if args.out.exists():
        shutil.rmtree(args.out)
    args.out.mkdir(parents=True)
    t0 = time.perf_counter()
    v = Validation(plan, args.out, args.np, jobs, stages)
    v.results["machine"] = machine()
    v.results["command"] = "make validate" + (" QUICK=1" if args.quick else "")
    v.results["argv"] = " ".join(["python -m fracnet.lab.validate", *(argv or sys.argv[1:])])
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
