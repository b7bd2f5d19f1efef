"""Calibration of the micro-parameters against laboratory macro-properties (Table 1, K_IC).

The knobs are the ones PFC users turn, applied so that Table 2's structure is kept (the
ratios between the minerals stay as published):

=====================  ======================================================  ==========
knob                   what it changes                                         mainly for
=====================  ======================================================  ==========
``modulus_scale``      contact modulus and parallel-bond modulus of every      E
                       mineral, x the factor
``stiffness_ratio``    normal-to-shear stiffness ratio of the particles and    nu
                       of the bonds of every mineral, set to the value
``sj_tensile_scale``   smooth-joint (grain-boundary) tensile strength, x       K_IC, sigma_t
``strength_scale``     parallel-bond tensile strength and cohesion of every    UCS
                       mineral and smooth-joint cohesion, x the factor
``sj_cohesion_scale``  smooth-joint cohesion, x a further factor (not solved   failure mode
                       for: fixed per calibration, 1 by default)
``sj_cohesion_ratio``  if set, the smooth-joint cohesion is this x the         failure mode
                       smooth-joint tensile strength (replaces the scaling;
                       Table 2's 165 / 12 keeps its grain-boundary shear)
``sj_friction_angle``  smooth-joint friction angle (deg; None: Table 2's)      failure mode
=====================  ======================================================  ==========

Procedure (:func:`calibrate`, ``fracnet calibrate``): every evaluation is an *ensemble*
(:class:`EnsembleEvaluator`): uniaxial compression, Brazilian and notched semi-circular
bend tests on several specimens (seeds), measured as the paper does (E and nu under plane
strain from the start of the test to half the peak, UCS at the peak), the Brazilian
strength 2 F / (pi D t) and K_IC by the ISRM SCB formula (:mod:`fracnet.lab.scb`), each the
mean over the specimens.  The four solved knobs x = (log modulus_scale, log stiffness_ratio,
log sj_tensile_scale, log strength_scale) are fitted to the five targets
y = (log E, nu, log UCS, log sigma_t(Brazilian), log K_IC) in the least-squares sense by a
secant (Broyden) Gauss-Newton iteration: the residuals are scaled by the bands (a target at
the edge of its band counts 1), the Jacobian starts from :data:`JACOBIAN0` and is updated
after every evaluation, steps are limited to a factor e per knob.  It stops when every target
is within ``band_fraction`` of its band, or after ``max_iterations``, and returns the best
evaluated point.  The tension target is the Brazilian strength: Martin's 9.3 +- 1.3 MPa is a
Brazilian value (docs/lab.md, "Tension").

Every evaluation is recorded (knobs, every specimen's values, means, wall time); the record
goes into the ``.json`` beside the calibrated material file, whose comments list every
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
from fracnet.paper import DERIVED, TARGETS
from fracnet.progress import LoopProgress, duration
from fracnet.repo import git_commit

#: The targets the knobs are fitted to (log scale except nu).
FIT_TARGETS = ("E", "nu", "ucs", "brazilian", "toughness")


@dataclass(frozen=True)
class Knobs:
    """The calibration knobs (see module docstring); the identity reproduces Table 2."""

    modulus_scale: float = 1.0
    stiffness_ratio: float | None = None  # None: Table 2's ratios unchanged
    sj_tensile_scale: float = 1.0
    strength_scale: float = 1.0
    sj_cohesion_scale: float = 1.0  # on top of strength_scale, smooth-joint cohesion only
    sj_cohesion_ratio: float | None = None  # cohesion = ratio x SJ tensile strength
    sj_friction_angle: float | None = None  # degrees; None: the base material's

    def __post_init__(self) -> None:
        if self.sj_cohesion_ratio is not None and not (
            self.sj_cohesion_ratio > 0 and math.isfinite(self.sj_cohesion_ratio)
        ):
            raise ValueError(
                f"sj_cohesion_ratio: must be a finite number > 0, got {self.sj_cohesion_ratio}"
            )
        if self.sj_friction_angle is not None and not 0 <= self.sj_friction_angle < 90:
            raise ValueError(
                f"sj_friction_angle: must be in [0, 90) degrees, got {self.sj_friction_angle}"
            )
        for name in ("modulus_scale", "sj_tensile_scale", "strength_scale", "sj_cohesion_scale"):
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
    tensile = sj.tensile_strength * knobs.sj_tensile_scale
    cohesion = sj.cohesion * knobs.strength_scale * knobs.sj_cohesion_scale
    if knobs.sj_cohesion_ratio is not None:
        cohesion = knobs.sj_cohesion_ratio * tensile
    sj = dataclasses.replace(
        sj,
        tensile_strength=tensile,
        cohesion=cohesion,
        friction_angle=(
            sj.friction_angle if knobs.sj_friction_angle is None else knobs.sj_friction_angle
        ),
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


#: An evaluator: knobs -> macro-properties {"E", "nu", "ucs", "brazilian", "toughness", ...}.
Evaluator = Callable[[Knobs], dict]

#: Initial Jacobian d(log E, nu, log UCS, log sigma_B, log K_IC) / d(log modulus_scale,
#: log stiffness_ratio, log sj_tensile_scale, log strength_scale).  Rows 1-3 from the
#: preliminary study of the first calibration (docs/lab.md): E scales with the moduli; the
#: ratio lowers E and raises nu; the grain-boundary tensile strength raises the UCS; the
#: other strengths raise the UCS and, through the damage before half the peak, lower E and
#: raise nu.  Rows 4-5 from the probes of this calibration (docs/lab.md, "Toughness"): the
#: Brazilian strength and K_IC follow the grain-boundary tensile strength; K_IC does not
#: move with the parallel-bond strengths, the smooth-joint cohesion or stiffness.
JACOBIAN0 = np.array(
    [
        [1.0, -0.38, 0.23, -0.32],
        [0.0, 0.09, -0.134, 0.135],
        [0.0, -0.275, 0.50, 0.56],
        [0.0, -0.10, 0.90, 0.10],
        [0.0, 0.0, 1.0, 0.0],
    ]
)


def _residual(values: dict, tg: dict, targets: tuple[str, ...] = FIT_TARGETS) -> np.ndarray:
    """Residuals (log ratios, nu absolute) of ``values`` against the target means."""
    out = []
    for k in targets:
        if k == "nu":
            out.append(values["nu"] - tg["nu"])
        else:
            out.append(math.log(values[k] / tg[k]))
    return np.array(out)


def _scale(targets: tuple[str, ...] = FIT_TARGETS) -> np.ndarray:
    """The band half-widths on the residuals' scale (log for all but nu)."""
    out = []
    for k in targets:
        mean, half = TARGETS[k]
        out.append(half if k == "nu" else math.log1p(half / mean))
    return np.array(out)


def _knobs_vector(k: Knobs) -> np.ndarray:
    return np.log([k.modulus_scale, k.stiffness_ratio or 1.5, k.sj_tensile_scale, k.strength_scale])


def _vector_knobs(x: np.ndarray, fixed: Knobs) -> Knobs:
    v = np.exp(x)
    return dataclasses.replace(
        fixed,
        modulus_scale=round(float(v[0]), 4),
        stiffness_ratio=round(float(v[1]), 4),
        sj_tensile_scale=round(float(v[2]), 4),
        strength_scale=round(float(v[3]), 4),
    )


def in_bands(values: dict, band_fraction: float = 1.0, targets=FIT_TARGETS) -> dict[str, bool]:
    """Each target's mean within ``band_fraction`` x its band."""
    out = {}
    for k in targets:
        mean, half = TARGETS[k]
        out[k] = abs(values[k] - mean) <= band_fraction * half
    return out


def converged(values: dict, band_fraction: float = 0.5, targets=FIT_TARGETS) -> bool:
    """Every fitted target within ``band_fraction`` of its band."""
    return all(in_bands(values, band_fraction, targets).values())


def calibrate(
    evaluate: Evaluator,
    start: Knobs | None = None,
    band_fraction: float = 0.5,
    max_iterations: int = 8,
    jacobian: np.ndarray | None = None,
    log: Callable[[str], None] = print,
    targets: tuple[str, ...] = FIT_TARGETS,
) -> tuple[Knobs, list[Evaluation]]:
    """The secant least-squares iteration of the module docstring with ``evaluate``.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(knobs) -> dict`` with at least the ``targets``.
    start : Knobs
        Start point (default: Table 2, stiffness ratio 1.5); its ``sj_cohesion_scale`` and
        ``sj_friction_angle`` stay fixed.
    band_fraction : float
        Stop when every target is within this fraction of its band.
    max_iterations : int
        Evaluations after the first.
    jacobian : ndarray (len(targets), 4)
        Initial Jacobian (default :data:`JACOBIAN0`).

    Returns
    -------
    knobs, history
        The best evaluated knobs (smallest largest band-scaled residual) and every
        evaluation.
    """
    tg = {k: v[0] for k, v in TARGETS.items()}
    knobs = start or Knobs(stiffness_ratio=1.5)
    if knobs.stiffness_ratio is None:
        knobs = dataclasses.replace(knobs, stiffness_ratio=1.5)
    jac = np.array(JACOBIAN0 if jacobian is None else jacobian, dtype=float)
    if jac.shape != (len(targets), 4):
        raise ValueError(f"jacobian: must be {len(targets)} x 4, got {jac.shape}")
    scale = _scale(targets)
    history: list[Evaluation] = []
    # at most 1 + max_iterations evaluations: the remaining time is an upper bound
    progress = LoopProgress("calibration", 1 + max_iterations, write=log)

    def run(k: Knobs) -> np.ndarray:
        t0 = time.perf_counter()
        values = evaluate(k)
        ev = Evaluation("ensemble", k, values, time.perf_counter() - t0)
        history.append(ev)
        progress.step(
            note=f"{dataclasses.asdict(k)} -> "
            + ", ".join(f"{n} {values[n]:.4g}" for n in targets)
            + f" ({duration(ev.wall_time)})"
        )
        return _residual(values, tg, targets) / scale

    x = _knobs_vector(knobs)
    f = run(knobs)
    js = jac / scale[:, None]
    best = (float(np.max(np.abs(f))), knobs)
    for _ in range(max_iterations):
        if converged(history[-1].values, band_fraction, targets):
            progress.close("converged")
            break
        dx = -np.linalg.lstsq(js, f, rcond=None)[0]
        dx *= min(1.0, 1.0 / float(np.max(np.abs(dx))))  # at most a factor e per knob
        k_new = _vector_knobs(x + dx, knobs)
        s = _knobs_vector(k_new) - x
        f_new = run(k_new)
        if float(s @ s) > 0:
            js += np.outer(f_new - f - js @ s, s) / float(s @ s)
        x, f = x + s, f_new
        score = float(np.max(np.abs(f)))
        if score < best[0]:
            best = (score, k_new)
    progress.close()
    return best[1], history


def history_to_json(history: list[Evaluation]) -> list[dict]:
    return [ev.to_dict() for ev in history]


@dataclass
class EnsembleEvaluator:
    """Evaluate knobs with the virtual laboratory on ensembles of specimens.

    ``specimens`` maps a test (``ucs``, ``brazilian``, ``scb``, optionally ``tension``) to
    the specimen summaries of :mod:`fracnet.lab.ensemble`; each evaluation runs every test
    on every specimen (``workers`` runs at a time, ``nprocs`` ranks each) in
    ``work_dir/NNN`` (kept: it is the record of the search) and returns the ensemble means
    (``E``, ``nu``, ``ucs``, ``brazilian``, ``toughness``, ...), plus ``stats`` (mean, s.d.,
    standard error, every specimen's value), ``cracks`` and ``wall`` per run.
    """

    specimens: dict
    work_dir: Path
    base: Material
    workers: int = 1
    nprocs: int = 1
    dt_fraction: float | None = None
    platens: dict | None = None
    count: int = 0
    log: Callable[[str], None] = print

    def settings(self) -> dict:
        from fracnet.lab.runner import LabSettings
        from fracnet.specimen.timestep import DT_FRACTION

        f = self.dt_fraction or DT_FRACTION
        return {
            t: LabSettings.for_test(
                t,
                dt_fraction=f,
                **({"platen": self.platens[t]} if self.platens and t in self.platens else {}),
            )
            for t in self.specimens
        }

    def __call__(self, knobs: Knobs) -> dict:
        from fracnet.lab.ensemble import ensemble_jobs, ensemble_values, run_jobs

        self.count += 1
        material = apply_knobs(self.base, knobs)
        root = Path(self.work_dir) / f"{self.count:03d}"
        jobs = ensemble_jobs(
            "eval",
            material,
            self.specimens,
            self.settings(),
            root,
            self.nprocs,
            label=f"evaluation {self.count}",
        )
        results = run_jobs(jobs, self.workers, stage=f"calibration {self.count}", log=self.log)
        ev = ensemble_values(results, "eval")
        if ev["failed"]:
            raise RuntimeError(f"calibration: runs failed: {', '.join(ev['failed'])}")
        out = dict(ev["means"])
        out["stats"] = ev["stats"]
        out["cracks"] = ev["cracks"]
        out["post_peak"] = ev["post_peak"]
        out["runs"] = {
            k: {"wall_time": r.wall_time, "directory": r.directory} for k, r in results.items()
        }
        with (Path(self.work_dir) / "evaluations.jsonl").open("a") as fh:  # survives a crash
            fh.write(
                json.dumps({"knobs": dataclasses.asdict(knobs), "values": out}, default=float)
                + "\n"
            )
        return out


# --------------------------------------------------------------------------- command line


def _values_only(values: dict) -> dict:
    """The record of an evaluation without the bulky per-run paths."""
    return {k: v for k, v in values.items() if k != "runs"}


def write_calibrated(
    path: str | Path,
    base: Material,
    knobs: Knobs,
    history: list[Evaluation],
    command: str,
    specimen: str,
    name: str = "Lac du Bonnet granite (calibrated, fracnet)",
    settings: dict | None = None,
    note: str | None = None,
) -> tuple[Path, Path]:
    """Write the calibrated material TOML and its ``.json`` record (every evaluation)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    material = apply_knobs(base, knobs, name=name)
    changes = changed_values(base, material)
    final = next((ev.values for ev in reversed(history) if ev.knobs == knobs), {})
    units = {
        "E": (1e9, "GPa"),
        "ucs": (1e6, "MPa"),
        "brazilian": (1e6, "MPa"),
        "toughness": (1e6, "MPa m^0.5"),
        "nu": (1.0, ""),
    }
    header = [
        "Lac du Bonnet granite: Table 2 of the paper recalibrated for fracnet's gbm/2d model",
        "(docs/lab.md, docs/validation.md), against Table 1 (sigma_t: Brazilian) and K_IC,",
        "as ensemble means over generated specimens, at the laboratory's time step.",
        "Written by `fracnet calibrate`; do not edit by hand (rerun the command instead).",
        f"command: {command}",
        f"specimens: {specimen}",
        f"commit: {git_commit()}",
        f"knobs: {dataclasses.asdict(knobs)}",
        "Smooth-joint stiffness factors multiply the parallel-bond stiffness (sj_kref pb,",
        "the default mapping of fracnet.bonds).",
        *([note] if note else []),
        "",
        "changed values (Table 2 -> calibrated):",
        *[f"  {n}: {a:.6g} -> {b:.6g}" for n, a, b in changes],
    ]
    if final:
        st = final.get("stats", {})
        parts = []
        for n in FIT_TARGETS:
            if n in final:
                sc, unit = units[n]
                sd = st.get(n, {}).get("sd")
                parts.append(
                    f"{n} {final[n] / sc:.4g}"
                    + (f" +- {sd / sc:.2g}" if sd is not None and math.isfinite(sd) else "")
                    + (f" {unit}" if unit else "")
                )
        header += ["", "ensemble means +- s.d. with this set: " + ", ".join(parts)]
    text = material_toml(material, header, source="fracnet calibrate from Table 2 (see header)")
    path.write_text(text + "\n")
    load_material(path)  # the file must be loadable
    record = path.with_suffix(".json")
    record.write_text(
        json.dumps(
            {
                "command": command,
                "specimens": specimen,
                "commit": str(git_commit()),
                "targets": {k: v[0] for k, v in TARGETS.items()},
                "bands": {k: v[1] for k, v in TARGETS.items()},
                "fit_targets": list(FIT_TARGETS),
                "derived": {k: list(v) for k, v in DERIVED.items()},
                "settings": {t: dataclasses.asdict(v) for t, v in (settings or {}).items()},
                "knobs": dataclasses.asdict(knobs),
                "changed": [{"field": n, "table2": a, "calibrated": b} for n, a, b in changes],
                "history": [{**ev.to_dict(), "values": _values_only(ev.values)} for ev in history],
                "note": note,
            },
            indent=1,
            default=float,
        )
        + "\n"
    )
    return path, record


#: The laboratory specimens of the calibration: test -> (preset, what is cut from it).
CALIBRATION_SPECIMENS = {
    "ucs": ("ucs_specimen.toml", None),
    "brazilian": ("brazilian_specimen.toml", "disk"),
    "scb": ("scb_specimen.toml", "scb"),
}


def calibration_specimens(
    work: Path, seeds, workers: int, log=print, tests=("ucs", "brazilian", "scb")
) -> dict:
    """Generate (or reuse) the calibration's specimens under ``work/specimens``."""
    from fracnet.lab import TEMPLATE_DIR
    from fracnet.lab.ensemble import cut_specimens, make_specimens

    out = {}
    for test in tests:
        preset, cut = CALIBRATION_SPECIMENS[test]
        parents = make_specimens(
            TEMPLATE_DIR / preset, seeds, work / "specimens" / preset[:-5], workers, log
        )
        out[test] = (
            parents
            if cut is None
            else cut_specimens(parents, work / "specimens" / f"{preset[:-5]}_{cut}", cut)
        )
    return out


def add_arguments(parser) -> None:
    parser.add_argument("--base", type=Path, default=None, help="base material (Table 2)")
    parser.add_argument("-o", "--out", type=Path, required=True, help="calibrated material TOML")
    parser.add_argument("--work", type=Path, required=True, help="directory of the runs")
    parser.add_argument("--np", type=int, default=1, help="MPI ranks per run")
    parser.add_argument("--jobs", type=int, default=2, help="runs at a time (jobs x np = cores)")
    parser.add_argument("--seeds", type=int, default=5, help="specimens per test (seeds 0..N-1)")
    parser.add_argument("--max-iterations", type=int, default=8)
    parser.add_argument(
        "--dt-fraction",
        type=float,
        default=None,
        help="time step as a fraction of the stable step (default: the laboratory's 0.25); "
        "with --max-iterations 0, the time-step convergence check of a set",
    )
    parser.add_argument(
        "--band-fraction",
        type=float,
        default=0.5,
        help="stop when every target is within this fraction of its band",
    )
    parser.add_argument(
        "--start",
        type=str,
        default=None,
        help="start knobs as JSON, e.g. '{\"modulus_scale\": 2.1, ...}'",
    )
    parser.add_argument("--name", type=str, default="Lac du Bonnet granite (calibrated, fracnet)")
    parser.add_argument("--note", type=str, default=None, help="a line for the header and record")


def main(args) -> int:
    import shlex
    import sys

    base = load_material(args.base) if args.base else load_material()
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    if args.seeds < 1 or args.jobs < 1 or args.np < 1:
        raise ValueError("--seeds, --jobs, --np: must be >= 1")
    if args.dt_fraction is not None and not 0 < args.dt_fraction <= 1:
        raise ValueError(f"--dt-fraction: must be in (0, 1], got {args.dt_fraction}")
    seeds = list(range(args.seeds))
    specimens = calibration_specimens(work, seeds, args.jobs * args.np)
    start = Knobs(stiffness_ratio=1.5)
    if args.start:
        start = Knobs(**json.loads(args.start))
    evaluator = EnsembleEvaluator(
        specimens, work, base, workers=args.jobs, nprocs=args.np, dt_fraction=args.dt_fraction
    )
    knobs, history = calibrate(
        evaluator, start=start, band_fraction=args.band_fraction, max_iterations=args.max_iterations
    )
    command = "fracnet calibrate " + shlex.join(sys.argv[2:] if len(sys.argv) > 2 else [])
    spec_text = ", ".join(
        f"{t}: inputs/lab/{CALIBRATION_SPECIMENS[t][0]} seeds {seeds[0]}-{seeds[-1]}"
        + (f" ({CALIBRATION_SPECIMENS[t][1]} cut)" if CALIBRATION_SPECIMENS[t][1] else "")
        for t in specimens
    )
    toml, record = write_calibrated(
        args.out,
        base,
        knobs,
        history,
        command,
        spec_text,
        name=args.name,
        settings=evaluator.settings(),
        note=args.note,
    )
    print(f"calibrated: {dataclasses.asdict(knobs)} -> {toml} (record {record})")
    return 0
