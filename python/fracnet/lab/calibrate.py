"""Calibration of the micro-parameters against laboratory macro-properties (Table 1).

The knobs are the ones PFC users turn, applied so that Table 2's structure is kept (the
ratios between the minerals stay as published):

=====================  ======================================================  ==========
knob                   what it changes                                         mainly for
=====================  ======================================================  ==========
``modulus_scale``      contact modulus and parallel-bond modulus of every      E
                       mineral, x the factor
``stiffness_ratio``    normal-to-shear stiffness ratio of the particles and    nu
                       of the bonds of every mineral, set to the value
``sj_tensile_scale``   smooth-joint (grain-boundary) tensile strength, x       tension
``strength_scale``     parallel-bond tensile strength and cohesion of every    UCS
                       mineral and smooth-joint cohesion, x the factor
=====================  ======================================================  ==========

Procedure (:func:`calibrate`, ``fracnet calibrate``): every evaluation is a full
uniaxial compression test and a direct-tension test on the same specimen, measured as
the paper does (E and nu under plane strain from the start of the test to half the peak,
UCS and tensile strength at the peak).  The four knobs x = (log modulus_scale,
log stiffness_ratio, log sj_tensile_scale, log strength_scale) are solved for the four
targets y = (log E, nu, log UCS, log T) by Broyden's method (a secant Newton method),
started from Table 2 with the Jacobian :data:`JACOBIAN0` (an estimate from preliminary runs,
not kept; only a starting guess) and updated after every evaluation; steps are limited to a
factor e per knob.  It stops when E, UCS and T are within ``tolerance`` (relative) and nu within
``nu_tolerance`` (absolute) of the targets (Table 1 means), or after ``max_iterations``.

The coupling matters: grain-boundary cracks start well before the peak, so E and nu at
half the peak include damage and differ from the intact elastic values (docs/validation.md,
open point a, measures both); an elastic-only calibration of nu would miss.

Every evaluation is recorded (knobs, macro-properties, wall time); the record goes into
``calibration.json`` beside the calibrated material file, whose comments list every
changed value.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fracnet.materials import Material, load_material

#: Experimental macro-properties of Lac du Bonnet granite (paper Table 1, Martin 1997).
TARGETS = {
    "E": (69.0e9, 5.8e9),
    "nu": (0.26, 0.04),
    "ucs": (200.0e6, 22.0e6),
    "tension": (9.3e6, 1.3e6),
    "ratio": (21.5, None),
}
#: The paper's PFC-GBM values of Table 1.
PAPER_PFC = {"E": 66.2e9, "nu": 0.24, "ucs": 203.6e6, "tension": 9.3e6, "ratio": 21.9}


@dataclass(frozen=True)
class Knobs:
    """The calibration knobs (see module docstring); the identity reproduces Table 2."""

    modulus_scale: float = 1.0
    stiffness_ratio: float | None = None  # None: Table 2's ratios unchanged
    sj_tensile_scale: float = 1.0
    strength_scale: float = 1.0

    def __post_init__(self) -> None:
        for name in ("modulus_scale", "sj_tensile_scale", "strength_scale"):
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"{name}: must be a finite number > 0, got {v}")
        if self.stiffness_ratio is not None and not (
            self.stiffness_ratio > 0 and math.isfinite(self.stiffness_ratio)
        ):
            raise ValueError(
                f"stiffness_ratio: must be a finite number > 0, got {self.stiffness_ratio}"
            )


def apply_knobs(base: Material, knobs: Knobs, name: str | None = None) -> Material:
    """The material ``base`` with the knobs applied (Table 2's structure kept)."""
    minerals = []
    for m in base.minerals:
        kw = {
            "contact_modulus": m.contact_modulus * knobs.modulus_scale,
            "pb_modulus": m.pb_modulus * knobs.modulus_scale,
            "pb_tensile_strength": m.pb_tensile_strength * knobs.strength_scale,
            "pb_cohesion": m.pb_cohesion * knobs.strength_scale,
        }
        if knobs.stiffness_ratio is not None:
            kw["contact_stiffness_ratio"] = knobs.stiffness_ratio
            kw["pb_stiffness_ratio"] = knobs.stiffness_ratio
        minerals.append(dataclasses.replace(m, **kw))
    sj = base.smooth_joint
    sj = dataclasses.replace(
        sj,
        tensile_strength=sj.tensile_strength * knobs.sj_tensile_scale,
        cohesion=sj.cohesion * knobs.strength_scale,
    )
    return dataclasses.replace(
        base, name=name or base.name, minerals=tuple(minerals), smooth_joint=sj
    )


def changed_values(base: Material, new: Material) -> list[tuple[str, float, float]]:
    """``(field, Table 2 value, new value)`` of every parameter that differs."""
    out = []
    for mb, mn in zip(base.minerals, new.minerals, strict=True):
        for f in dataclasses.fields(mb):
            a, b = getattr(mb, f.name), getattr(mn, f.name)
            if isinstance(a, float) and not math.isclose(a, b, rel_tol=1e-12):
                out.append((f"minerals.{mb.name}.{f.name}", a, b))
    for group in ("smooth_joint", "hydraulic"):
        ob, on = getattr(base, group), getattr(new, group)
        for f in dataclasses.fields(ob):
            a, b = getattr(ob, f.name), getattr(on, f.name)
            if not math.isclose(a, b, rel_tol=1e-12):
                out.append((f"{group}.{f.name}", a, b))
    return out


def _num(v: float) -> str:
    text = f"{v:.12g}"
    return text if any(c in text for c in ".en") else text + ".0"


def material_toml(material: Material, header: list[str], source: str) -> str:
    """TOML text of ``material`` in the format of ``inputs/materials/lac_du_bonnet.toml``."""
    lines = [f"# {h}" if h else "#" for h in header]
    lines += ["", f'name = "{material.name}"', f'source = "{source}"', ""]
    for m in material.minerals:
        lines.append(f"[minerals.{m.name}]")
        for f in dataclasses.fields(m):
            if f.name != "name":
                lines.append(f"{f.name} = {_num(getattr(m, f.name))}")
        lines.append("")
    for group in ("smooth_joint", "hydraulic"):
        lines.append(f"[{group}]")
        obj = getattr(material, group)
        for f in dataclasses.fields(obj):
            lines.append(f"{f.name} = {_num(getattr(obj, f.name))}")
        lines.append("")
    return "\n".join(lines)


@dataclass
class Evaluation:
    """One evaluation of the model: the knobs and what the virtual lab measured."""

    stage: str
    knobs: Knobs
    values: dict
    wall_time: float

    def to_dict(self) -> dict:
        return {
            "stage": self.stage,
            "knobs": dataclasses.asdict(self.knobs),
            "values": self.values,
            "wall_time": self.wall_time,
        }


#: An evaluator: knobs -> macro-properties {"E", "nu", "ucs", "tension", ...} (SI).
Evaluator = Callable[[Knobs], dict]

#: Initial Jacobian d(log E, nu, log UCS, log T) / d(log modulus_scale, log stiffness_ratio,
#: log sj_tensile_scale, log strength_scale), from the preliminary study (docs/lab.md):
#: E scales with the moduli; the ratio lowers E and raises nu; the grain-boundary tensile
#: strength sets T and part of the UCS; the other strengths raise the UCS and, through the
#: damage before half the peak, lower E and raise nu.
JACOBIAN0 = np.array(
    [
        [1.0, -0.38, 0.23, -0.32],
        [0.0, 0.09, -0.134, 0.135],
        [0.0, -0.275, 0.50, 0.56],
        [0.0, -0.128, 1.0, 0.0],
    ]
)


def _residual(values: dict, tg: dict) -> np.ndarray:
    return np.array(
        [
            math.log(values["E"] / tg["E"]),
            values["nu"] - tg["nu"],
            math.log(values["ucs"] / tg["ucs"]),
            math.log(values["tension"] / tg["tension"]),
        ]
    )


def _knobs_vector(k: Knobs) -> np.ndarray:
    return np.log([k.modulus_scale, k.stiffness_ratio or 1.5, k.sj_tensile_scale, k.strength_scale])


def _vector_knobs(x: np.ndarray) -> Knobs:
    v = np.exp(x)
    return Knobs(
        modulus_scale=round(float(v[0]), 4),
        stiffness_ratio=round(float(v[1]), 4),
        sj_tensile_scale=round(float(v[2]), 4),
        strength_scale=round(float(v[3]), 4),
    )


def converged(values: dict, tg: dict, tolerance: float, nu_tolerance: float) -> bool:
    """E, UCS, T within ``tolerance`` (relative) and nu within ``nu_tolerance``."""
    return (
        abs(values["E"] / tg["E"] - 1) <= tolerance
        and abs(values["nu"] - tg["nu"]) <= nu_tolerance
        and abs(values["ucs"] / tg["ucs"] - 1) <= tolerance
        and abs(values["tension"] / tg["tension"] - 1) <= tolerance
    )


def calibrate(
    evaluate: Evaluator,
    targets: dict | None = None,
    start: Knobs | None = None,
    tolerance: float = 0.03,
    nu_tolerance: float = 0.01,
    max_iterations: int = 10,
    jacobian: np.ndarray | None = None,
    log: Callable[[str], None] = print,
) -> tuple[Knobs, list[Evaluation]]:
    """Broyden iteration of the module docstring with ``evaluate``.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(knobs) -> dict`` with at least ``E``, ``nu``, ``ucs``, ``tension``.
    targets : dict
        Overrides of the Table 1 means (``E``, ``nu``, ``ucs``, ``tension``).
    start : Knobs
        Start point (default: Table 2, stiffness ratio 1.5).
    tolerance, nu_tolerance : float
        Convergence test (:func:`converged`).
    max_iterations : int
        Evaluations after the first.
    jacobian : ndarray (4, 4)
        Initial Jacobian (default :data:`JACOBIAN0`).

    Returns
    -------
    knobs, history
        The best evaluated knobs (smallest scaled residual) and every evaluation.
    """
    tg = {k: v[0] for k, v in TARGETS.items()}
    tg.update(targets or {})
    knobs = start or Knobs(stiffness_ratio=1.5)
    if knobs.stiffness_ratio is None:
        knobs = dataclasses.replace(knobs, stiffness_ratio=1.5)
    jac = np.array(JACOBIAN0 if jacobian is None else jacobian, dtype=float)
    if jac.shape != (4, 4):
        raise ValueError(f"jacobian: must be 4 x 4, got {jac.shape}")
    history: list[Evaluation] = []
    # residual scale for ranking: relative tolerance on logs, nu_tolerance on nu
    scale = np.array([tolerance, nu_tolerance, tolerance, tolerance])

    def run(k: Knobs) -> np.ndarray:
        t0 = time.perf_counter()
        values = evaluate(k)
        ev = Evaluation("strength", k, values, time.perf_counter() - t0)
        history.append(ev)
        log(
            f"[{len(history)}] {dataclasses.asdict(k)} -> E {values['E'] / 1e9:.2f} GPa, "
            f"nu {values['nu']:.3f}, UCS {values['ucs'] / 1e6:.1f} MPa, "
            f"T {values['tension'] / 1e6:.2f} MPa ({ev.wall_time:.0f} s)"
        )
        return _residual(values, tg)

    x = _knobs_vector(knobs)
    f = run(knobs)
    best = (float(np.max(np.abs(f) / scale)), knobs)
    for _ in range(max_iterations):
        if converged(history[-1].values, tg, tolerance, nu_tolerance):
            break
        try:
            dx = -np.linalg.solve(jac, f)
        except np.linalg.LinAlgError:
            dx = -np.linalg.lstsq(jac, f, rcond=None)[0]
        dx *= min(1.0, 1.0 / float(np.max(np.abs(dx))))  # at most a factor e per knob
        k_new = _vector_knobs(x + dx)
        s = _knobs_vector(k_new) - x
        f_new = run(k_new)
        if float(s @ s) > 0:
            jac += np.outer(f_new - f - jac @ s, s) / float(s @ s)
        x, f = x + s, f_new
        score = float(np.max(np.abs(f) / scale))
        if score < best[0]:
            best = (score, k_new)
    return best[1], history


def history_to_json(history: list[Evaluation]) -> list[dict]:
    return [ev.to_dict() for ev in history]


def load_calibration(path: str | Path) -> dict:
    """Read a ``calibration.json`` written by ``fracnet calibrate``."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"calibration: {str(path)!r} does not exist")
    return json.loads(path.read_text())


def default_base() -> Material:
    return load_material()


@dataclass
class LabEvaluator:
    """Evaluate knobs with the virtual laboratory on one specimen.

    ``elastic``: a ``break no`` compression run to ``elastic_strain``; ``strength``: a full
    compression test and a direct-tension test. Each evaluation runs in its own directory
    ``work_dir/NNN_stage`` (kept: it is the record of the search).
    """

    specimen_dir: Path
    work_dir: Path
    base: Material
    nprocs: int = 1
    elastic_strain: float = 4.0e-4
    ucs_platen: float = 0.05
    tension_platen: float = 0.01
    dt: float = 1.0e-7
    sj_reference: str = "pb"
    count: int = 0

    def __call__(self, knobs: Knobs, stage: str = "strength") -> dict:
        from fracnet.lab.results import analyse_run
        from fracnet.lab.runner import LabSettings, run_lab_test

        self.count += 1
        material = apply_knobs(self.base, knobs)
        root = Path(self.work_dir) / f"{self.count:03d}_{stage}"
        if stage == "elastic":
            st = LabSettings(
                platen=self.ucs_platen,
                dt=self.dt,
                breaking=False,
                max_strain=self.elastic_strain,
                sj_reference=self.sj_reference,
            )
            run = run_lab_test("ucs", self.specimen_dir, root, material, st, self.nprocs)
            r = analyse_run(run.directory, "ucs")
            return {"E": r.E, "nu": r.nu, "E_gauge": r.E_gauge, "nu_gauge": r.nu_gauge}
        if stage != "strength":
            raise ValueError(f"stage: unknown calibration stage {stage!r}")
        ucs = run_lab_test(
            "ucs",
            self.specimen_dir,
            root / "ucs",
            material,
            LabSettings(platen=self.ucs_platen, dt=self.dt, sj_reference=self.sj_reference),
            self.nprocs,
        )
        ten = run_lab_test(
            "tension",
            self.specimen_dir,
            root / "tension",
            material,
            LabSettings(
                platen=self.tension_platen,
                dt=self.dt,
                max_strain=0.005,
                sj_reference=self.sj_reference,
            ),
            self.nprocs,
        )
        ru = analyse_run(ucs.directory, "ucs")
        rt = analyse_run(ten.directory, "tension")
        return {
            "E": ru.E,
            "nu": ru.nu,
            "ucs": ru.strength,
            "tension": rt.strength,
            "ratio": ru.strength / rt.strength,
            "ucs_post_peak": ru.post_peak,
            "tension_post_peak": rt.post_peak,
        }


# --------------------------------------------------------------------------- command line


def git_commit(path: str | Path = ".") -> str:
    """Commit hash of the repository at ``path`` (``unknown`` outside git)."""
    import subprocess

    try:
        out = subprocess.run(
            ["git", "-C", str(path), "rev-parse", "--short=12", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        )
        dirty = subprocess.run(
            ["git", "-C", str(path), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        return out.stdout.strip() + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def write_calibrated(
    path: str | Path,
    base: Material,
    knobs: Knobs,
    history: list[Evaluation],
    command: str,
    specimen: str,
) -> tuple[Path, Path]:
    """Write the calibrated material TOML and its ``.json`` record next to it."""
    path = Path(path)
    material = apply_knobs(base, knobs, name="Lac du Bonnet granite (calibrated, fracnet)")
    changes = changed_values(base, material)
    final = next((ev.values for ev in reversed(history) if ev.knobs == knobs), {})
    header = [
        "Lac du Bonnet granite: Table 2 of the paper recalibrated for fracnet's gbm/2d model on",
        "the generated 100 x 250 mm specimen (docs/lab.md, docs/validation.md).",
        "Written by `fracnet calibrate`; do not edit by hand (rerun the command instead).",
        f"command: {command}",
        f"specimen: {specimen}",
        f"commit: {git_commit(Path(__file__).parent)}",
        f"knobs: {dataclasses.asdict(knobs)}",
        "Smooth-joint stiffness factors multiply the parallel-bond stiffness (sj_kref pb,",
        "the default mapping of fracnet.bonds).",
        "",
        "changed values (Table 2 -> calibrated):",
        *[f"  {name}: {a:.6g} -> {b:.6g}" for name, a, b in changes],
    ]
    if final:
        header += [
            "",
            "measured with this set: "
            + ", ".join(
                f"{n} {final[n] / (1e9 if n == 'E' else 1e6 if n in ('ucs', 'tension') else 1):.4g}"
                for n in ("E", "nu", "ucs", "tension")
                if n in final
            )
            + " (E GPa, UCS and T MPa)",
        ]
    text = material_toml(material, header, source="fracnet calibrate from Table 2 (see header)")
    path.write_text(text + "\n")
    load_material(path)  # the file must be loadable
    record = path.with_suffix(".json")
    record.write_text(
        json.dumps(
            {
                "command": command,
                "specimen": specimen,
                "commit": git_commit(Path(__file__).parent),
                "targets": {k: v[0] for k, v in TARGETS.items()},
                "bands": {k: v[1] for k, v in TARGETS.items()},
                "knobs": dataclasses.asdict(knobs),
                "changed": [{"field": n, "table2": a, "calibrated": b} for n, a, b in changes],
                "history": history_to_json(history),
            },
            indent=1,
        )
        + "\n"
    )
    return path, record


def add_arguments(parser) -> None:
    parser.add_argument(
        "--specimen",
        type=Path,
        default=None,
        help="specimen directory (default: generate inputs/lab/ucs_specimen.toml in WORK)",
    )
    parser.add_argument("--base", type=Path, default=None, help="start material (Table 2)")
    parser.add_argument("-o", "--out", type=Path, required=True, help="calibrated material TOML")
    parser.add_argument("--work", type=Path, required=True, help="directory of the runs")
    parser.add_argument("--np", type=int, default=1, help="MPI ranks per run")
    parser.add_argument("--max-iterations", type=int, default=10)
    parser.add_argument("--tolerance", type=float, default=0.03, help="relative, E UCS T")
    parser.add_argument("--nu-tolerance", type=float, default=0.01, help="absolute, nu")


def main(args) -> int:
    import shlex
    import sys

    from fracnet.lab import TEMPLATE_DIR

    base = load_material(args.base) if args.base else load_material()
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    spec = args.specimen
    spec_text = str(spec)
    if spec is None:
        from fracnet.specimen.build import generate, write_specimen
        from fracnet.specimen.params import load_params

        spec = work / "specimen"
        write_specimen(generate(load_params(TEMPLATE_DIR / "ucs_specimen.toml")), spec, plots=False)
        spec_text = "inputs/lab/ucs_specimen.toml (generated into WORK/specimen)"
    evaluator = LabEvaluator(Path(spec), work, base, nprocs=args.np)
    knobs, history = calibrate(
        evaluator,
        tolerance=args.tolerance,
        nu_tolerance=args.nu_tolerance,
        max_iterations=args.max_iterations,
    )
    command = "fracnet calibrate " + shlex.join(sys.argv[2:] if len(sys.argv) > 2 else [])
    toml, record = write_calibrated(args.out, base, knobs, history, command, spec_text)
    print(f"calibrated: {dataclasses.asdict(knobs)} -> {toml} (record {record})")
    return 0
