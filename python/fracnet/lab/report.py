"""Write ``docs/validation.md`` and its figures from the results of :mod:`fracnet.lab.validate`.

Every number comes from the results dictionary of the run (``validation.json``), from the
run directories it names, from the material files, or from the calibration records
``inputs/materials/*_calibrated.json``. The prose around them is fixed text; statements
that depend on a result (a band met or not, a check passed or not) are computed, by the
verdict functions of this module (tested in ``tests/python/test_lab_flow.py``).
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np

from fracnet.paper import DERIVED, DIRECT_OVER_BRAZILIAN, PAPER_PFC, TARGETS
from fracnet.repo import INPUTS

MPa, GPa = 1e6, 1e9
RATIO_TOLERANCE = 0.10  # "near 21.5": within 10 %
QUASI_STATIC_TOLERANCE = 0.02  # halving the loading rate changes the peak by less
#: The paper's Fig. 12 mechanism, our reading of its caption and text: inter-grain tensile
#: cracks are most of the cracks, intra-grain tensile cracks "a small number", and
#: inter-grain shear cracks present (red lines): at least this fraction of the cracks at the
#: post-peak stage, a population visible in a crack map.
SHEAR_PRESENT = 0.01
MATERIAL_LABELS = {
    "table2": "Table 2",
    "calibrated": "calibrated",
    "shear": "calibrated, shear kept",
}
TEST_LABELS = {
    "ucs": "uniaxial compression",
    "tension": "direct tension",
    "brazilian": "Brazilian",
    "scb": "SCB",
}


def _f(v, scale: float = 1.0, digits: int = 3, unit: str = "") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    x = float(v) / scale
    text = f"{x:.{digits}g}" if abs(x) < 1e4 else f"{x:.{digits}e}"
    return text + (f" {unit}" if unit else "")


def _g(d: dict | None, *keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def _ok(x) -> bool:
    return x is not None and isinstance(x, int | float) and math.isfinite(float(x))


def mean_sd(stat: dict | None, scale: float = 1.0, digits: int = 3) -> str:
    """'mean +- sd (n)' of a :func:`fracnet.lab.ensemble.summary`."""
    if not stat or not _ok(stat.get("mean")):
        return "n/a"
    text = _f(stat["mean"], scale, digits)
    if _ok(stat.get("sd")):
        text += f" +- {_f(stat['sd'], scale, 2)}"
    if stat.get("n"):
        text += f" ({stat['n']})"
    return text


def in_band(value, key: str, table: dict | None = None) -> bool | None:
    """Is ``value`` inside the band of ``key`` (TARGETS, or ``table``)?  The ratio counts
    as near its mean within :data:`RATIO_TOLERANCE`."""
    if not _ok(value):
        return None
    mean, half = (table or TARGETS)[key]
    if half is None:
        return abs(value / mean - 1) <= RATIO_TOLERANCE
    return abs(value - mean) <= half


def _yes(b: bool | None) -> str:
    return "n/a" if b is None else ("yes" if b else "**no**")


def convergence_verdict(change: float, se_reference: float, se_change: float) -> str:
    """The time-step criterion (docs/lab.md) on one quantity: the change of the ensemble mean
    from dt to dt/2 against the standard error of the mean at dt ('pass' / 'fail'), and
    whether the change is detectable at all against its own standard error (2 SE)."""
    if not (_ok(change) and _ok(se_reference)):
        return "n/a"
    verdict = "yes" if abs(change) < se_reference else "**no**"
    if _ok(se_change):
        verdict += (
            " (within 2 SE of the change: not significant)"
            if abs(change) <= 2 * se_change
            else " (beyond 2 SE of the change: significant)"
        )
    return verdict


def quasi_static_verdict(change: float, se: float, tol: float = QUASI_STATIC_TOLERANCE) -> str:
    """'meets' if the 2-SE interval of the relative change lies inside +-tol, 'fails' if it
    lies outside, else 'unresolved'; the resolution is 2 SE against tol."""
    if not (_ok(change) and _ok(se)):
        return "n/a"
    if abs(change) + 2 * se < tol:
        return f"meets the {tol:.0%} criterion"
    if abs(change) - 2 * se > tol:
        return f"**fails** the {tol:.0%} criterion (rate dependent)"
    return (
        f"**unresolved**: the 2-SE interval ({2 * se:.1%}) straddles {tol:.0%}"
        if 2 * se >= tol
        else f"**unresolved**: the interval reaches past {tol:.0%}"
    )


def runs_to_resolve(change: float, se: float, n: int, tol: float = QUASI_STATIC_TOLERANCE):
    """Specimens needed for the 2-SE interval of a paired change to clear +-tol, if the
    change and the per-specimen scatter s = SE sqrt(n) stay as measured:
    n' > (2 s / | tol - |change| |)^2.  None if the change sits at tol."""
    if not (_ok(change) and _ok(se)) or n < 2:
        return None
    gap = abs(tol - abs(change))
    if gap == 0:
        return None
    return int(math.ceil((2.0 * se * math.sqrt(n) / gap) ** 2 - 1e-9))


def mechanism_verdict(census: dict | None) -> tuple[bool | None, str]:
    """Does a crack census (test -> when -> key -> summary) at the post-peak end of the UCS
    test show the paper's mechanism (:data:`SHEAR_PRESENT`)?"""
    end = _g(census, "ucs", "end")
    if not end:
        return None, "n/a"

    def m(k):
        return _g(end, k, "mean") or 0.0

    total = m("total")
    if not total:
        return None, "no cracks"
    shear = m("boundary_shear") / total
    intra = (m("intra_tensile") + m("intra_shear")) / total
    gb_t = m("boundary_tensile") / total
    ok = shear >= SHEAR_PRESENT and gb_t > 0.5 and 0 < intra < gb_t
    text = (
        f"inter-grain tensile {gb_t:.1%}, inter-grain shear {shear:.1%}, intra-grain "
        f"{intra:.1%} of {total:.0f} cracks"
    )
    return ok, text


def _rel(img: Path, report: Path) -> str:
    try:
        return str(img.resolve().relative_to(report.resolve().parent))
    except ValueError:
        return str(img)


def _record(name: str) -> dict | None:
    p = INPUTS / "materials" / name
    return json.loads(p.read_text()) if p.is_file() else None


class Report:
    def __init__(self, results: dict, report: Path, img: Path, out: Path):
        self.r = results
        self.report = Path(report)
        self.img = Path(img)
        self.out = Path(out)
        self.lines: list[str] = []
        self.figures: list[Path] = []
        self.section_no = 0

    # -------------------------------------------------------------- primitives
    def add(self, *lines: str) -> None:
        self.lines.extend(lines)

    def section(self, title: str) -> None:
        self.section_no += 1
        self.add(f"## {self.section_no}. {title}", "")

    def table(self, header: list[str], rows: list[list[str]]) -> None:
        self.add("| " + " | ".join(header) + " |", "|" + "---|" * len(header))
        for row in rows:
            self.add("| " + " | ".join(str(c) for c in row) + " |")
        self.add("")

    def figure(self, path: Path | None, caption: str) -> None:
        if path is None or not Path(path).is_file():
            self.add(f"*(figure not produced: {caption})*", "")
            return
        self.figures.append(Path(path))
        self.add(f"![{caption}]({_rel(Path(path), self.report)})", "", f"*{caption}*", "")

    def ens(self, tag: str) -> dict:
        return _g(self.r, "ensembles", tag) or {}

    def stat(self, tag: str, q: str) -> dict | None:
        return _g(self.r, "ensembles", tag, "stats", q)

    def mean(self, tag: str, q: str):
        return _g(self.r, "ensembles", tag, "stats", q, "mean")

    def run_dir(self, key: str) -> Path | None:
        d = _g(self.r, "runs", key, "directory")
        return Path(d) if d else None

    def group_dirs(self, tag: str, test: str) -> list[Path]:
        keys = [k for k in (_g(self.r, "groups", tag) or []) if k.split("/")[1] == test]
        out = [self.run_dir(k) for k in keys]
        return [d for d in out if d is not None and (d / "curve.txt").is_file()]

    def tags(self) -> list[str]:
        return [t for t in ("table2", "calibrated", "shear") if self.ens(t)]

    # -------------------------------------------------------------- figures
    def make_figures(self) -> dict[str, Path | None]:
        from fracnet.lab import plots
        from fracnet.lab.results import read_cracks

        figs: dict[str, Path | None] = {}
        self.img.mkdir(parents=True, exist_ok=True)
        for old in self.img.glob("*.png"):
            old.unlink()

        def attempt(name: str, func):
            try:
                figs[name] = func()
            except Exception as exc:  # a missing run leaves its figure out, noted in the text
                figs[name] = None
                self.r.setdefault("figure_errors", {})[name] = f"{type(exc).__name__}: {exc}"

        first = _g(self.r, "specimens", "ucs", "per_seed")
        if first:
            spec = Path(first[0]["directory"]) / "minerals.png"
            if spec.is_file():
                attempt("specimen", lambda: Path(shutil.copy(spec, self.img / "specimen_ucs.png")))
        titles = {
            "ucs": "Uniaxial compression, every specimen",
            "tension": "Direct tension, every specimen",
            "brazilian": "Brazilian (2F/(pi D t)), every specimen",
            "scb": "SCB: load against roller displacement, every specimen",
        }
        for test in ("ucs", "tension", "brazilian", "scb"):
            groups = [
                (MATERIAL_LABELS[t], self.group_dirs(t, test), test)
                for t in self.tags()
                if self.group_dirs(t, test)
            ]
            if groups:
                attempt(
                    f"{test}_curves",
                    lambda groups=groups, test=test: plots.plot_ensemble_curves(
                        groups,
                        self.img / f"{test}_curves.png",
                        titles[test],
                        lateral=test in ("ucs", "tension"),
                    ),
                )
        for tag in self.tags():
            if tag == "table2":
                continue
            for test, kind in (("ucs", "ucs"), ("scb", "scb"), ("brazilian", "disk")):
                dirs = self.group_dirs(tag, test)
                sp = _g(self.r, "specimens", kind, "per_seed") or []
                if not dirs or not sp:
                    continue
                s0 = sp[0]
                if kind == "ucs":
                    box = (0.0, s0["width"], 0.0, s0["height"])
                else:
                    c, rad = s0["centre"], 0.5 * s0["diameter"]
                    box = (c[0] - rad, c[0] + rad, c[1] - (0 if kind == "scb" else rad), c[1] + rad)
                attempt(
                    f"{tag}_{test}_cracks",
                    lambda d=dirs[0], tag=tag, test=test, box=box: plots.plot_crack_map(
                        read_cracks(d / "cracks.dump"),
                        self.img / f"{tag}_{test}_cracks.png",
                        box,
                        title=f"{MATERIAL_LABELS[tag]}, {TEST_LABELS[test]}, specimen 0, end",
                    ),
                )
        perm = _g(self.r, "permeability", "per_seed")
        d = self.run_dir("permeability/s0") if perm else None
        if d is not None:

            def flow_fig():
                from fracnet.lab.results import read_curve

                f = read_curve(d / "flow.txt")
                t = f["time"]
                q_in = -np.gradient(f["into_inlet"], t)
                q_out = np.gradient(f["into_outlet"], t)
                return plots.plot_flow(
                    t, q_in, q_out, self.img / "permeability_flow.png", "Darcy test, left -> right"
                )

            attempt("permeability", flow_fig)
        return figs

    # -------------------------------------------------------------- sections
    def header(self) -> None:
        m = self.r.get("machine", {})
        plan = self.r.get("plan", {})
        quick = plan.get("name") == "quick"
        self.add(
            "# Validation report: virtual laboratory, calibration, permeability",
            "",
            "Generated by `" + self.r.get("command", "make validate") + "` "
            "(`fracnet.lab.validate` + `fracnet.lab.report`); do not edit: rerun it. "
            "Every number and figure below comes from that run, except the calibration "
            "searches, which are the records written by `fracnet calibrate` "
            "(`inputs/materials/*_calibrated.json`). Methods and decisions: `docs/lab.md`. "
            "Every laboratory figure is the mean +- standard deviation over the specimens of "
            "an ensemble (seeds of the generator; the count in brackets).",
            "",
        )
        if quick:
            self.add(
                "> **QUICK mode** (`make validate QUICK=1`): small specimens, few seeds and "
                "faster loading than the full run. The values are those of these small "
                "specimens: they are not the calibrated full-size values and need not fall in "
                "the bands.",
                "",
            )
        failures = self.r.get("failures") or []
        if failures:
            self.add("**Failed stages:** " + "; ".join(failures), "")
        cpu = _g(self.r, "cpu_time", "children")
        wall = self.r.get("wall_time")
        self.table(
            ["item", "value"],
            [
                ["date", m.get("date", "n/a")],
                ["commit", f"`{m.get('commit', 'n/a')}`"],
                ["machine", f"{m.get('cores', 'n/a')} cores, {m.get('cpu', 'n/a')}"],
                [
                    "load average at start / end (other work on the machine)",
                    f"{_fmt_load(m.get('load_average_start'))} / "
                    f"{_fmt_load(m.get('load_average_end'))}",
                ],
                ["OS / Python", f"{m.get('os', 'n/a')} / {m.get('python', 'n/a')}"],
                ["LAMMPS", m.get("lammps", "n/a")],
                [
                    "runs at a time x MPI ranks per run",
                    f"{self.r.get('jobs', 'n/a')} x {self.r.get('ranks_per_run', 'n/a')}",
                ],
                ["specimens per ensemble (seeds)", str(len(plan.get("seeds") or []))],
                [
                    "mode / stages",
                    f"{plan.get('name', 'n/a')} / "
                    + ", ".join(self.r.get("stages_selected") or []),
                ],
                ["total wall time", _f(wall, 60, 3, "min")],
                [
                    "CPU time of all runs (wall time on 2 free cores would be half)",
                    _f(cpu, 60, 3, "min"),
                ],
            ],
        )

    def specimens(self, figs) -> None:
        sp = self.r.get("specimens", {})
        self.section("Specimens")
        rows = []
        for key in ("ucs", "disk", "scb"):
            s = sp.get(key)
            if not s:
                continue
            if key == "disk":
                size = f"D = {_f(s.get('diameter'), 1e-3, 3)} mm"
            elif key == "scb":
                size = (
                    f"R = {_f(s.get('radius'), 1e-3, 3)} mm, a = {_f(s.get('notch'), 1e-3, 3)} mm, "
                    f"s = {_f(s.get('span'), 1e-3, 3)} mm"
                )
            else:
                size = f"{_f(s.get('width'), 1e-3, 3)} x {_f(s.get('height'), 1e-3, 3)} mm"
            gb = (
                s["grain_boundary_bonds"] / s["bonds"]
                if _ok(s.get("bonds")) and _ok(s.get("grain_boundary_bonds"))
                else None
            )
            rows.append(
                [
                    key,
                    f"`{s['preset']}`",
                    size,
                    ", ".join(str(x) for x in s.get("seeds", [0])),
                    _f(s.get("particles"), 1, 4),
                    _f(s.get("bonds"), 1, 4),
                    _f(gb, 1, 2),
                    _f(s.get("porosity"), 1, 3),
                ]
            )
        self.table(
            [
                "specimen",
                "preset",
                "size",
                "seeds",
                "particles (mean)",
                "bonds (mean)",
                "grain-boundary fraction",
                "porosity",
            ],
            rows,
        )
        self.figure(figs.get("specimen"), "UCS specimen, seed 0 (Fig. 11): grains by mineral")

    def timestep(self) -> None:
        ts = self.r.get("timestep")
        self.section("Time step")
        if not ts:
            self.add("*(stage not run)*", "")
            return
        rows = []
        for tag, kinds in ts.items():
            for kind, t in kinds.items():
                rows.append(
                    [
                        MATERIAL_LABELS.get(tag, tag),
                        f"{kind} (seed {t['seed']})",
                        _f(t["radius_min"], 1e-3, 4, "mm"),
                        _f(t["mass_min"], 1, 4, "kg/m"),
                        _f(t["stiffness_max"], 1, 4, "N/m"),
                        _f(t["dt_stable"], 1, 4, "s"),
                        _f(t["dt"], 1, 4, "s"),
                        _f(t["critical"], 1, 4, "s"),
                        _f(t["dt_over_critical"], 1, 3),
                    ]
                )
        frac = next(iter(next(iter(ts.values())).values()))["fraction"]
        self.add(
            "The laboratory derives its time step from the material and the specimen "
            "(`fracnet.lab.timestep`): dt_s = sqrt(m_min / k_max), the mass of the smallest "
            "disk against the normal spring of the stiffest bond (contact plus parallel bond, "
            f"or smooth joint), and runs at dt = {frac} dt_s (`DT_FRACTION`, chosen by the "
            "convergence study of the next sections). Check: 2 / omega_max, the stability "
            "limit of velocity Verlet, from the largest eigenvalue of the assembled stiffness "
            "and mass matrices of the intact specimen (translation and rotation of every disk, "
            "normal, shear and bending springs of every bond). `specimen_stable_step` takes an "
            "`extra_stiffness` in parallel with the stiffest bond: the hook for the fluid spring "
            "of `fix pore/network` with the pore-volume term (docs/physics-fluid.md), not used "
            "in these "
            "fluid-free tests.",
            "",
        )
        self.table(
            [
                "material",
                "specimen",
                "smallest radius",
                "m_min",
                "k_max",
                "dt_s",
                "dt used",
                "2 / omega_max",
                "dt / (2 / omega_max)",
            ],
            rows,
        )
        crit = [t["critical_over_stable"] for k in ts.values() for t in k.values()]
        if crit:
            self.add(
                f"2 / omega_max is {min(crit):.2f}-{max(crit):.2f} dt_s on these specimens: the "
                "coupled shear-rotation modes of the disks are stiffer than a disk on its "
                "stiffest normal spring, so dt_s alone overstates the stable step, and the step "
                f"dt = {frac} dt_s runs at {min(crit) and frac / max(crit):.2f}-"
                f"{frac / min(crit):.2f} of the stability limit. The former fixed "
                "dt = 1e-7 s was 0.46 dt_s of the calibrated material on the UCS specimen.",
                "",
            )

    def table1(self, figs) -> None:
        tags = self.tags()
        self.section("Table 1 side by side")
        spec = [
            (
                "Young's modulus E (GPa), secant to half the peak",
                "E",
                GPa,
                "69 +- 5.8",
                PAPER_PFC["E"],
                "E",
            ),
            (
                "Poisson's ratio nu, secant to half the peak",
                "nu",
                1,
                "0.26 +- 0.04",
                PAPER_PFC["nu"],
                "nu",
            ),
            ("UCS sigma_c (MPa)", "ucs", MPa, "200 +- 22", PAPER_PFC["ucs"], "ucs"),
            (
                "tensile strength sigma_t, Brazilian (MPa)",
                "brazilian",
                MPa,
                "9.3 +- 1.3",
                None,
                "brazilian",
            ),
            (
                "ratio sigma_c / sigma_t (Brazilian)",
                "ratio",
                1,
                "21.5",
                PAPER_PFC["ratio"],
                "ratio",
            ),
            (
                "fracture toughness K_IC, SCB (MPa m^0.5)",
                "toughness",
                MPa,
                f"1.72 +- {TARGETS['toughness'][1] / MPa:.2f} (band: see text)",
                None,
                "toughness",
            ),
        ]
        rows = []
        for label, q, scale, exp, paper, band in spec:
            row = [label, exp, _f(paper, scale, 4) if paper is not None else "n/a"]
            inband = []
            for t in tags:
                st = self.stat(t, q)
                row.append(mean_sd(st, scale, 4) if q != "ratio" else _f(_g(st, "mean"), 1, 3))
                inband.append(_yes(in_band(_g(st, "mean"), band)))
            rows.append(row + inband)
        self.add(
            "E and nu: plane strain, secant from the start of the compression test to half the "
            "peak (the paper's method), platen strain. sigma_t: the Brazilian test, which is "
            "the test behind Martin's 9.3 +- 1.3 MPa (section 'Which test the tensile strength "
            "calibrates'). K_IC: the notched semi-circular bend test (section 'Fracture "
            "toughness'). Bands: the experimental mean +- its spread; "
            f"the ratio counts as near 21.5 within {RATIO_TOLERANCE:.0%}. 'Table 2' is the "
            "paper's parameter set run unchanged on our specimens. 'paper PFC-GBM' is Table 1's "
            "numerical column (its sigma_t, 9.3 MPa, is a direct-tension value).",
            "",
        )
        self.table(
            [
                "property",
                "experiment (Martin)",
                "paper PFC-GBM",
                *(f"fracnet, {MATERIAL_LABELS[t]}" for t in tags),
                *(f"{MATERIAL_LABELS[t]} in band" for t in tags),
            ],
            rows,
        )
        extra = [
            ("E, nu intact: tangent over 2-15 % of the peak (GPa, -)", "E_intact", "nu_intact"),
            ("E' = E/(1-nu^2) intact, for fracture closed forms (GPa)", "E_prime_intact", None),
            ("E, nu with the gauge strain (bands at 1/4 and 3/4 height)", "E_gauge", "nu_gauge"),
            ("E, nu in direct tension (start to half peak)", "E_tension", "nu_tension"),
        ]
        rows = []
        for label, qe, qn in extra:
            row = [label]
            for t in tags:
                text = mean_sd(self.stat(t, qe), GPa, 3)
                if qn:
                    text += ", " + mean_sd(self.stat(t, qn), 1, 3)
                row.append(text)
            rows.append(row)
        rows.append(
            [
                "direct tension sigma_t (MPa); derived target 0.77 x 9.3 = "
                f"{DERIVED['tension'][0] / MPa:.2f} +- {DERIVED['tension'][1] / MPa:.2f}"
            ]
            + [
                mean_sd(self.stat(t, "tension"), MPa, 3)
                + " (in band: "
                + _yes(in_band(self.mean(t, "tension"), "tension", DERIVED))
                + ")"
                for t in tags
            ]
        )
        rows.append(
            ["direct / Brazilian (crystalline rock: about 0.77)"]
            + [_f(_ratio(self.mean(t, "tension"), self.mean(t, "brazilian")), 1, 3) for t in tags]
        )
        rows.append(
            ["axial strain at the UCS peak"]
            + [mean_sd(self.stat(t, "ucs_strain_at_peak"), 1, 3) for t in tags]
        )
        rows.append(
            ["runs that reached the post-peak drop (UCS / tension / Brazilian / SCB)"]
            + [
                " / ".join(
                    _f(_g(self.ens(t), "post_peak", x), 1, 2)
                    for x in ("ucs", "tension", "brazilian", "scb")
                )
                for t in tags
            ]
        )
        self.table(["further measurements", *(MATERIAL_LABELS[t] for t in tags)], rows)
        mod = _g(self.r, "moduli", "calibrated") or {}
        self.add(
            "The intact moduli are the elastic response before the first grain-boundary cracks "
            "(which start near 10-15 % of the peak); the secant values to half the peak include "
            "that damage. The intact E' (calibrated: "
            f"{_f(mod.get('E_prime_intact'), GPa, 4)} GPa) is the modulus handed to "
            "fracture-mechanics closed forms; it is written to `validate_out/moduli.json` and "
            "`validation.json` (`moduli`) for the hydraulics work (its Sneddon measurement is "
            "the cross-check).",
            "",
        )
        for test, cap in (
            (
                "ucs",
                "Uniaxial compression: stress against axial (solid) and lateral (dashed) "
                "strain, every specimen",
            ),
            ("tension", "Direct tension through gripped platens, every specimen"),
            ("brazilian", "Brazilian test: 2F/(pi D t) against platen strain, every specimen"),
        ):
            self.figure(figs.get(f"{test}_curves"), cap)

    def tension(self) -> None:
        self.section("Which test the tensile strength calibrates")
        tags = [t for t in self.tags() if t != "table2"]
        t = tags[0] if tags else None
        sb, sd = (self.mean(t, "brazilian"), self.mean(t, "tension")) if t else (None, None)
        self.add(
            "Decision: **the Brazilian test is calibrated to 9.3 +- 1.3 MPa**, and direct "
            "tension is reported beside it against the value derived from it. Source: "
            "Martin's 9.3 +- 1.3 MPa for Lac du Bonnet granite (the paper's Table 1 "
            "experiment, its reference [43], Martin 1997) is a Brazilian (indirect) tensile "
            "strength ([physics-notes](architecture.md#external-references)); the paper "
            "compared its *direct* tension test with it. "
            "Calibrating a direct-tension model to a Brazilian number mixes test types. "
            "Direct tension of crystalline rock is about "
            f"{DIRECT_OVER_BRAZILIAN} x its Brazilian strength (Nicksiar & Martin 2013, "
            "[physics-notes](architecture.md#external-references)), i.e. "
            f"{DERIVED['tension'][0] / MPa:.2f} +- "
            f"{DERIVED['tension'][1] / MPa:.2f} MPa here. The ratio sigma_c / sigma_t = 21.5 "
            "of Table 1 is then UCS over the Brazilian strength.",
            "",
        )
        if _ok(sb) and _ok(sd):
            r = sd / sb
            self.add(
                f"Measured ({MATERIAL_LABELS[t]}): Brazilian {sb / MPa:.2f} MPa ("
                + ("inside" if in_band(sb, "brazilian") else "outside")
                + f" 9.3 +- 1.3), direct {sd / MPa:.2f} MPa ("
                + ("inside" if in_band(sd, "tension", DERIVED) else "outside")
                + f" the derived band), direct / Brazilian {r:.2f} against the rock's "
                f"{DIRECT_OVER_BRAZILIAN}. The Brazilian disk has D = "
                f"{_f(_g(self.r, 'specimens', 'disk', 'diameter'), 1e-3, 3)} mm: the 100 mm disk "
                "of the first report (38 particles across) gave 1.5 x the strength of the same "
                "material at 150 mm (docs/lab.md, 'Brazilian disk size').",
                "",
            )

    def toughness(self, figs) -> None:
        self.section("Fracture toughness: notched semi-circular bend (SCB)")
        s = _g(self.r, "specimens", "scb") or {}
        self.add(
            "Method: the ISRM suggested method (Kuruppu, Obara, Ayatollahi, Chong & Funatsu "
            "2014, *ISRM-suggested method for determining the mode I static fracture "
            "toughness using semi-circular bend specimen*, Rock Mech. Rock Eng. 47:267-274), "
            "K_IC = Y' P_max sqrt(pi a) / (2 R t), with the SM's geometry factor "
            "Y' = -1.297 + 9.516 (s/2R) - (0.47 + 16.457 (s/2R)) beta + "
            "(1.071 + 34.401 (s/2R)) beta^2, beta = a/R (a fit valid for 0.4 <= beta <= 0.6, "
            "0.5 <= s/2R <= 0.8); t = 1 m in plane strain. Specimen: the half disk of R = "
            f"{_f(s.get('radius'), 1e-3, 3)} mm cut from the square of section 'Specimens' (the "
            "SM asks D >= 76 mm), a sharp straight notch a = "
            f"{_f(s.get('notch'), 1e-3, 3)} mm (beta = 0.5: every bond crossing the notch line "
            "removed, `fracnet lab scb-cut`); two specimens per square (the upper half and the "
            "mirrored lower half); every roller over or under a disk it touches first and "
            "vertically, the supports the most symmetric such pair inside +-0.8 R "
            f"(placed span s = {_f(s.get('span'), 1e-3, 3)} mm and Y' = "
            f"{_f(s.get('geometry_factor'), 1, 4)}, means over the specimens; each specimen's "
            "K_IC uses its own placed span). Loading "
            "(`inputs/lab/scb.in`): frictionless 5 mm rollers (harmonic cylinder walls) as "
            "supports and load, the loading roller moving down at "
            f"{_f(_g(self.r, 'plan', 'platens', 'scb'), 1, 2)} m/s, the disk under it "
            "pinned sideways (a frictionless three-roller set-up "
            "walks off its supports; the laboratory roller's friction does the same job). "
            "K_IC is computed from the peak of the load (3-row moving average).",
            "",
        )
        tags = self.tags()
        rows = []
        for t in tags:
            st = self.stat(t, "toughness") or {}
            rows.append(
                [
                    MATERIAL_LABELS[t],
                    mean_sd(st, MPa, 3),
                    ", ".join(_f(v, MPa, 3) for v in st.get("values", [])),
                    mean_sd(self.stat(t, "scb_peak_load"), 1e3, 3),
                    _yes(in_band(st.get("mean"), "toughness")),
                ]
            )
        self.table(
            ["material", "K_IC (MPa m^0.5)", "every specimen", "P_max (kN/m)", "in 1.72 +- 0.24"],
            rows,
        )
        self.add(
            "K_IC = 1.72 MPa m^0.5 is the paper's value (its KGD section, after Martin); the "
            "paper gives no spread, so its band is the relative spread of Table 1's tensile "
            f"strength, 1.3 / 9.3 = 14 % (+-{TARGETS['toughness'][1] / MPa:.2f}): the same "
            "grain-boundary bonds carry both. The characteristic length (K_IC / sigma_t)^2 = "
            f"{(1.72 / 9.3) ** 2 * 100:.1f} cm is comparable to the ligament R - a = "
            f"{_f((s.get('radius') or 0) - (s.get('notch') or 0), 1e-2, 2)} cm, so the SCB "
            "measures an apparent toughness at this size, as a laboratory SCB of granite does.",
            "",
        )
        self.figure(figs.get("scb_curves"), "SCB: load against roller displacement")
        for t in tags:
            self.figure(
                figs.get(f"{t}_scb_cracks"),
                f"SCB, {MATERIAL_LABELS[t]}, specimen 0: cracks at the end",
            )

    def cracks(self, figs) -> None:
        self.section("Cracks by mode and kind")
        self.add(
            "Mean +- s.d. over the specimens of the counts of broken bonds at the peak and at "
            "the end (post-peak: the runs stop once the stress has fallen to 0.8 of the peak, "
            "the stage of the paper's Fig. 12). intra = parallel bond inside a grain, boundary "
            "= smooth joint between grains. 'intra shear under tension': parallel bonds that "
            "failed in the shear mode while their normal stress was tensile (open point (b)).",
            "",
        )
        keys = (
            "total",
            "boundary_tensile",
            "boundary_shear",
            "intra_tensile",
            "intra_shear",
            "intra_shear_under_tension",
        )
        rows = []
        for t in self.tags():
            for test in ("ucs", "tension", "brazilian", "scb"):
                cen = _g(self.ens(t), "cracks", test) or {}
                for when in ("peak", "end"):
                    c = cen.get(when) or {}
                    rows.append(
                        [
                            MATERIAL_LABELS[t],
                            TEST_LABELS[test],
                            when,
                            *(mean_sd(c.get(k), 1, 3) for k in keys),
                        ]
                    )
        self.table(
            [
                "material",
                "test",
                "at",
                "total",
                "boundary tensile",
                "boundary shear",
                "intra tensile",
                "intra shear",
                "intra shear under tension",
            ],
            rows,
        )
        self.add(
            'The paper (Fig. 12b and Sect. 3.2, UCS test at 0.8 of the peak after it): "a lot '
            "of microscopic tensile cracks (blue) propagate along the grain boundaries. A small "
            'number of tensile cracks (black) cross the grains"; the caption also draws '
            "inter-grain shear cracks (red). It gives no counts; our reading of that mechanism: "
            "inter-grain tensile cracks the majority, intra-grain cracks a minority, and "
            f"inter-grain shear cracks present, at least {SHEAR_PRESENT:.0%} of the cracks.",
            "",
        )
        verdicts = []
        for t in self.tags():
            ok, text = mechanism_verdict(_g(self.ens(t), "cracks"))
            verdicts.append(
                f"{MATERIAL_LABELS[t]}: {text} at the end of the UCS test: "
                + (
                    "the paper's mechanism"
                    if ok
                    else "**not** the paper's mechanism"
                    if ok is not None
                    else "n/a"
                )
            )
        self.add("; ".join(verdicts) + ".", "")
        self.add(*self.shear_parameter_text(), "")
        for t in self.tags():
            if t != "table2":
                self.figure(
                    figs.get(f"{t}_ucs_cracks"),
                    f"UCS, {MATERIAL_LABELS[t]}, specimen 0: cracks at the end (post-peak; cf. "
                    "Fig. 12b; blue tensile, red shear)",
                )

    def shear_parameter_text(self) -> list[str]:
        """Which parameter removes the shear cracks: the grain boundaries' cohesion over their
        tensile strength in each material file."""
        from fracnet.materials import CALIBRATED, CALIBRATED_SHEAR, DEFAULT_MATERIAL, load_material

        mats = {"table2": load_material(DEFAULT_MATERIAL), "calibrated": load_material(CALIBRATED)}
        if CALIBRATED_SHEAR.is_file():
            mats["shear"] = load_material(CALIBRATED_SHEAR)
        parts = []
        for t, m in mats.items():
            sj = m.smooth_joint
            parts.append(
                f"{MATERIAL_LABELS[t]}: cohesion {sj.cohesion / MPa:.4g} MPa, tensile strength "
                f"{sj.tensile_strength / MPa:.3g} MPa, "
                f"ratio {sj.cohesion / sj.tensile_strength:.3g}, "
                f"friction angle {sj.friction_angle:.3g} deg"
            )
        return [
            "The parameter that removes the shear cracks is the smooth-joint (grain-boundary) "
            "**cohesion** relative to the smooth-joint tensile strength: the calibration's "
            "common strength factor multiplies the parallel-bond strengths *and* the joint "
            "cohesion (to reach the UCS), while the joint tensile strength has its own factor, "
            "so the cohesion-to-tension ratio of the grain boundaries grows and a boundary "
            "fails in tension before its shear strength c + sigma tan(phi) is reached (probes "
            "with a lower cohesion: docs/lab.md, 'Shear cracks'). "
            "Grain-boundary strengths: "
            + "; ".join(parts)
            + ". The 'shear kept' set ties the cohesion to Table 2's ratio (165 / 12) of the "
            "joint tensile strength (`sj_cohesion_ratio`) and is calibrated like the other "
            "(section 'Calibration')."
        ]

    def convergence(self) -> None:
        self.section("Time-step convergence: dt to dt/2")
        a, b = self.ens("calibrated"), self.ens("calibrated_half_dt")
        if not a or not b:
            self.add("*(stage not run)*", "")
            return
        from fracnet.lab.ensemble import paired_change

        rows = []
        for label, q, scale in (
            ("E secant (GPa)", "E", GPa),
            ("nu secant", "nu", 1),
            ("UCS (MPa)", "ucs", MPa),
            ("sigma_t Brazilian (MPa)", "brazilian", MPa),
            ("K_IC (MPa m^0.5)", "toughness", MPa),
            ("E intact (GPa)", "E_intact", GPa),
            ("nu intact", "nu_intact", 1),
            ("direct tension (MPa)", "tension", MPa),
        ):
            va, vb = _g(a, "stats", q, "values"), _g(b, "stats", q, "values")
            if not va or not vb or len(va) != len(vb):
                continue
            c = paired_change(va, vb)
            rows.append(
                [
                    label,
                    mean_sd(_g(a, "stats", q), scale, 4),
                    mean_sd(_g(b, "stats", q), scale, 4),
                    _f(c["abs_change"], scale, 3),
                    _f(c["se_reference"], scale, 3),
                    _f(c["se_difference"], scale, 3),
                    convergence_verdict(c["abs_change"], c["se_reference"], c["se_difference"]),
                ]
            )
        dt = _g(self.r, "timestep", "calibrated", "ucs", "dt")
        frac = _g(self.r, "plan", "dt_fraction")
        self.add(
            f"The calibrated ensembles again at dt/2 ({_f(frac and frac / 2, 1, 3)} dt_s; UCS "
            f"specimen: dt = {_f(dt, 1, 3)} s -> {_f(dt and dt / 2, 1, 3)} s), same specimens. "
            "Criterion (docs/lab.md): each Table 1 quantity changes by less than the standard "
            "error of its ensemble mean at dt. The change's own standard error (from the "
            "per-specimen differences) tells whether a change is detectable: a bonded-disk "
            "peak moves by a few per cent when only round-off changes (a cascade), so per "
            "specimen the dt/2 run is a new realisation of the peak.",
            "",
        )
        self.table(
            [
                "quantity",
                "dt",
                "dt/2",
                "change of the mean",
                "SE of the mean at dt",
                "SE of the change",
                "change < SE (issue criterion)",
            ],
            rows,
        )

    def quasi_static(self) -> None:
        self.section("Quasi-static loading")
        a, b = self.ens("calibrated"), self.ens("calibrated_half_rate")
        if not a or not b:
            self.add("*(stage not run)*", "")
            return
        from fracnet.lab.ensemble import paired_change

        plan = self.r.get("plan", {})
        rows = []
        changes = []
        for test, q in (
            ("ucs", "ucs"),
            ("tension", "tension"),
            ("brazilian", "brazilian"),
            ("scb", "toughness"),
        ):
            va, vb = _g(a, "stats", q, "values"), _g(b, "stats", q, "values")
            if not va or not vb or len(va) != len(vb):
                continue
            c = paired_change(va, vb)
            changes.append((test, c, c["n"]))
            rows.append(
                [
                    TEST_LABELS[test],
                    f"{_g(plan, 'platens', test)} m/s",
                    mean_sd(_g(a, "stats", q), MPa, 4),
                    mean_sd(_g(b, "stats", q), MPa, 4),
                    f"{c['change']:+.1%}" if _ok(c["change"]) else "n/a",
                    f"{c['se_change']:.1%}" if _ok(c["se_change"]) else "n/a",
                    quasi_static_verdict(c["change"], c["se_change"]),
                ]
            )
        self.add(
            "Each calibrated test again at half the platen (grip, roller) speed on the same "
            f"specimens; the criterion is a change of the peak below {QUASI_STATIC_TOLERANCE:.0%}"
            ". The change is the relative change of the ensemble mean, its standard error that "
            "of the per-specimen relative changes; the check *resolves* 2 % when the 2-SE "
            "interval lies wholly inside (meets) or outside (fails) +-2 %. Peaks in MPa "
            "(K_IC in MPa m^0.5).",
            "",
        )
        self.table(
            [
                "test",
                "speed of each platen",
                "peak",
                "peak at half speed",
                "change",
                "SE of the change",
                "verdict",
            ],
            rows,
        )
        needs = []
        for test, c, n in changes:
            k = runs_to_resolve(c["change"], c["se_change"], n)
            if "unresolved" in quasi_static_verdict(c["change"], c["se_change"]) and k:
                needs.append(f"{TEST_LABELS[test]}: about {k} specimens")
        if needs:
            self.add(
                f"Runs needed to resolve {QUASI_STATIC_TOLERANCE:.0%} where it is unresolved, "
                "if the change and the per-specimen scatter stay as measured: "
                + "; ".join(needs)
                + f" (this run: {changes[0][2]} per test).",
                "",
            )

    def calibration(self) -> None:
        self.section("Calibration")
        for name, tag in (
            ("lac_du_bonnet_calibrated.json", "calibrated"),
            ("lac_du_bonnet_shear_calibrated.json", "shear"),
        ):
            rec = _record(name)
            if not rec:
                self.add(f"*(no record {name})*", "")
                continue
            self.calibration_record(rec, tag)

    def calibration_record(self, rec: dict, tag: str) -> None:
        k = rec["knobs"]
        self.add(
            f"**{MATERIAL_LABELS[tag]}** (`inputs/materials/{_material_file(tag)}`). Procedure "
            "(`fracnet calibrate`, docs/lab.md): four solved knobs that keep Table 2's "
            "structure -- a common factor on every contact and parallel-bond modulus (E), one "
            "normal-to-shear stiffness ratio for particles and bonds (nu), a factor on the "
            "smooth-joint tensile strength (K_IC, sigma_t) and a common factor on the "
            "parallel-bond strengths and the smooth-joint cohesion (UCS) -- fitted to the five "
            "targets (E, nu, UCS, Brazilian sigma_t, K_IC), residuals scaled by the bands, by a "
            "secant least-squares iteration; every evaluation is the ensemble of UCS, "
            "Brazilian and SCB tests on the specimens below, at the laboratory's time step.",
            "",
            f"Command: `{rec['command']}`; specimens: {rec.get('specimens')}; commit "
            f"`{rec['commit']}`.",
            "",
            "Result: " + ", ".join(f"{n} {v}" for n, v in k.items() if v is not None) + ".",
            "",
        )
        if rec.get("note"):
            self.add(rec["note"], "")
        rows = []
        for i, ev in enumerate(rec["history"], 1):
            kn, v = ev["knobs"], ev["values"]
            st = v.get("stats", {})
            rows.append(
                [
                    str(i),
                    str(kn["modulus_scale"]),
                    str(kn["stiffness_ratio"]),
                    str(kn["sj_tensile_scale"]),
                    str(kn["strength_scale"]),
                    mean_sd(st.get("E"), GPa, 3),
                    mean_sd(st.get("nu"), 1, 3),
                    mean_sd(st.get("ucs"), MPa, 4),
                    mean_sd(st.get("brazilian"), MPa, 3),
                    mean_sd(st.get("toughness"), MPa, 3),
                    _f(ev.get("wall_time"), 60, 3, "min"),
                ]
            )
        self.add("Search history (every evaluation; ensemble mean +- s.d. (specimens)):", "")
        self.table(
            [
                "#",
                "modulus x",
                "ratio",
                "SJ tension x",
                "strength x",
                "E (GPa)",
                "nu",
                "UCS (MPa)",
                "sigma_t B (MPa)",
                "K_IC",
                "wall",
            ],
            rows,
        )
        self.add("Every changed value (all others are Table 2's):", "")
        self.table(
            ["parameter", "Table 2", "calibrated", "factor"],
            [
                [
                    f"`{c['field']}`",
                    f"{c['table2']:.4g}",
                    f"{c['calibrated']:.4g}",
                    f"{c['calibrated'] / c['table2']:.4g}",
                ]
                for c in rec["changed"]
            ],
        )

    def open_points(self) -> None:
        from fracnet.materials import CALIBRATED, DEFAULT_MATERIAL, load_material

        self.section("Open points of the bond model")
        rows = []
        for tag in ("table2", "calibrated"):
            for ref in ("pb", "linear"):
                e = self.ens(f"{tag}_elastic_{ref}")
                rows.append(
                    [
                        MATERIAL_LABELS[tag],
                        ref,
                        mean_sd(_g(e, "stats", "E"), GPa, 4),
                        mean_sd(_g(e, "stats", "nu"), 1, 3),
                    ]
                )
        self.add(
            "**(a) What the smooth-joint stiffness factors (0.65) multiply.** Intact elastic "
            "response (bonds unbreakable, compression to a platen strain of 4e-4, secant "
            "moduli: linear without damage), with the factors applied to the parallel-bond "
            "stiffness (`pb`, our default) or to the linear contact stiffness (`linear`), on "
            "every UCS specimen:",
            "",
        )
        self.table(["material", "reference", "E intact (GPa)", "nu intact"], rows)
        pb = _g(self.ens("table2_elastic_pb"), "stats", "E", "mean")
        lin = _g(self.ens("table2_elastic_linear"), "stats", "E", "mean")
        if _ok(pb) and _ok(lin):
            self.add(
                f"With Table 2 as published `pb` gives {pb / GPa:.3g} GPa and `linear` "
                f"{lin / GPa:.3g} GPa ({abs(lin / pb - 1):.0%} apart), both far from the "
                "paper's 66.2 GPa: the gap comes from the packing rather than from this "
                "choice, which the published values cannot settle. We keep `pb` (the default "
                "of `fracnet.bonds`) and calibrate with it: the calibrated moduli absorb the "
                "difference.",
                "",
            )
        self.add(
            "**(b) Mohr-Coulomb envelope of the parallel bonds.** c - sigma tan(phi) reaches "
            "zero at sigma = c / tan(phi); where that is below the tensile strength, a bond "
            "in pure tension fails in the shear mode:",
            "",
        )
        rows = []
        mats = {"Table 2": load_material(DEFAULT_MATERIAL), "calibrated": load_material(CALIBRATED)}
        for tag, mat in mats.items():
            for m in mat.minerals:
                z = m.pb_cohesion / math.tan(math.radians(m.pb_friction_angle))
                rows.append(
                    [
                        tag,
                        m.name,
                        _f(z, MPa, 4),
                        _f(m.pb_tensile_strength, MPa, 4),
                        "yes" if z < m.pb_tensile_strength else "no",
                    ]
                )
        self.table(
            [
                "set",
                "mineral",
                "c / tan(phi) (MPa)",
                "sigma_c (MPa)",
                "pure tension fails in shear mode",
            ],
            rows,
        )
        uts = [
            f"{MATERIAL_LABELS[t]} {TEST_LABELS[x]}: "
            + mean_sd(_g(self.ens(t), "cracks", x, "end", "intra_shear_under_tension"), 1, 2)
            for t in self.tags()
            for x in ("ucs", "tension")
        ]
        self.add(
            "The calibration scales cohesion and tensile strength of the parallel bonds by the "
            "same factor, so the property persists; in the laboratory runs intra-grain cracks "
            "are few (section 'Cracks by mode and kind') and those that failed in shear under "
            "tension number "
            + ", ".join(uts)
            + ". We did not add a tension cut-off to the shear envelope (it is not in Table "
            "2's model).",
            "",
        )

    def permeability(self, figs) -> None:
        p = self.r.get("permeability")
        self.section("Permeability of the intact specimen")
        if not p:
            self.add("*(not measured: stage skipped or failed)*", "")
            return
        st = p["stats"]
        self.add(
            "Every UCS specimen, calibrated material (hydraulic parameters of Table 2: a0 = "
            "5e-7 m, F0 = 1e4 N/m, mu = 1e-3 Pa s, Kf = 6.5 GPa), particles fixed (no "
            "integrator), `fix pore/network` with the pores of the `left` set at "
            f"{_f(p['pressure_drop'], MPa, 3)} MPa and of the `right` set at 0 (`scheme "
            f"explicit`, `dt auto 0.5`), {_f(p.get('flow_time'), 1, 3)} s of flow. **The "
            "permeability is Darcy's**: the steady flux through the specimen, "
            "k = q mu L / (dP W); it is what controls leak-off. Eq. 25 is the paper's estimate "
            "from the channel apertures, reported beside it.",
            "",
        )
        self.table(
            ["quantity", "mean +- s.d. (specimens)"],
            [
                [
                    "**Darcy permeability, steady flux of fix pore/network (m^2)**",
                    "**" + mean_sd(st.get("darcy_fix"), 1, 3) + "**",
                ],
                [
                    "Darcy, direct steady solve of the same networks (m^2)",
                    mean_sd(st.get("darcy_solve"), 1, 3),
                ],
                [
                    "Eq. 25, k_p = sum L w^3 / (12 V), the paper's estimate (m^2)",
                    mean_sd(st.get("eq25"), 1, 3),
                ],
                ["paper, Eq. 25 (m^2)", "1.02e-17"],
                ["Eq. 25 / Darcy", mean_sd(st.get("ratio"), 1, 3)],
                [
                    "inflow - outflow mismatch at the end (steadiness)",
                    mean_sd(st.get("flux_mismatch"), 1, 2),
                ],
                [
                    "affine (lattice-like) estimate sum a^3 b^2 / (24 L V) (m^2)",
                    mean_sd(st.get("affine"), 1, 3),
                ],
                ["factor (L/b)^2, channel-weighted", mean_sd(st.get("length_factor"), 1, 3)],
                [
                    "channels; mean aperture (m); mean length (m)",
                    f"{mean_sd(st.get('channels'), 1, 4)}; "
                    f"{mean_sd(st.get('mean_aperture'), 1, 3)}; "
                    f"{mean_sd(st.get('mean_length'), 1, 3)}",
                ],
            ],
        )
        lf = _g(st, "length_factor", "mean")
        self.add(
            "Why Eq. 25 exceeds the Darcy value: Eq. 25 adds every channel's conductance times "
            "its full length, as if all channels were aligned with the pressure gradient and "
            "the fluid crossed a distance L per channel. In 2D only the component along the "
            "gradient carries flow (directional average: factor 2), and the fluid moves between "
            "pore centres, a distance b across each channel, shorter than the cubic-law length "
            "L = the particle-centre distance (factor (L/b)^2). On these networks the affine "
            f"estimate gives 2 (L/b)^2 = {_f(lf and 2 * lf, 1, 3)}; the rest of the measured "
            "ratio is the non-affine part. The paper's 1.02e-17 m^2 is an Eq. 25 number.",
            "",
        )
        self.figure(
            figs.get("permeability"),
            "Darcy test (specimen 0): fluxes out of the inlet "
            "and into the outlet set approach the same steady value",
        )

    def hydraulic_fracture(self) -> None:
        """Where hydraulic fracture is validated (the KGD stage of earlier versions is gone;
        an old ``validation.json`` with a ``kgd`` entry renders without it)."""
        self.section("Hydraulic fracture")
        self.add(
            "KGD, Sneddon, the fracture toughness of slits and the breakdown time are validated "
            "by the hydraulic-fracture campaign, `make validate-hydraulics` "
            "(`python -m fracnet.hydrofrac`), with the mass-conserving fluid model against the "
            "closed forms and the KGD transition solution: report "
            "[docs/hydraulics.md](hydraulics.md).",
            "",
        )

    def timings(self) -> None:
        self.section("Timings and commands")
        st = self.r.get("stages", {})
        self.table(
            ["stage", "status", "wall time"],
            [[k, v["status"], _f(v["wall_time"], 1, 3, "s")] for k, v in st.items()],
        )
        runs = self.r.get("runs", {})
        groups: dict[tuple[str, str], list[dict]] = {}
        for key, v in runs.items():
            tag = v.get("tag") or key.split("/")[0]
            groups.setdefault((tag, v["test"]), []).append(v)
        rows = []
        for (tag, test), vs in groups.items():
            walls = [v["wall_time"] for v in vs]
            steps = [v["steps"] for v in vs if v.get("steps")]
            parts = [self._particles(tag, test, v) for v in vs]
            cost = [
                v["wall_time"] * v["nprocs"] / (v["steps"] * n) * 1e6
                for v, n in zip(vs, parts, strict=True)
                if v.get("steps") and n and test != "permeability"
            ]
            rows.append(
                [
                    tag,
                    test,
                    str(len(vs)),
                    str(vs[0].get("nprocs")),
                    _f(np.mean(steps) if steps else None, 1, 3),
                    _f(np.mean(walls), 1, 3, "s"),
                    _f(np.sum(walls), 60, 3, "min"),
                    _f(np.mean(cost) if cost else None, 1, 3),
                    f"{sum(v.get('lost_atom_warnings') or 0 for v in vs)} / "
                    f"{sum(v.get('lost_bond_warnings') or 0 for v in vs)}",
                ]
            )
        self.table(
            [
                "runs",
                "test",
                "count",
                "ranks",
                "steps (mean)",
                "wall (mean)",
                "wall (sum)",
                "us per particle-step",
                "lost-atom / lost-bond warnings",
            ],
            rows,
        )
        self.add(
            "us per particle-step = wall time x ranks / (steps x particles), under the machine "
            "load of the header (the runs share the cores with each other and with other work). "
            "Lost-atom and lost-bond warnings: post-peak, disks ejected through the free sides "
            "and broken joints stretched beyond the ghost cutoff are dropped with a warning "
            "(the decks' `thermo_modify lost warn lost/bond warn`).",
            "",
            "Commands: `" + self.r.get("command", "") + "` runs `" + self.r.get("argv", "") + "`. "
            "Each run directory holds `command.txt` with its `lmp` command line; to repeat a "
            "test by hand, e.g. the calibrated UCS test on one specimen:",
            "",
            "```",
            "fracnet specimen inputs/lab/ucs_specimen.toml -o run/ucs",
            "fracnet lab ucs run/ucs -o run/ucs_test --material "
            "inputs/materials/lac_du_bonnet_calibrated.toml",
            "fracnet specimen inputs/lab/scb_specimen.toml -o run/square && "
            "fracnet lab scb-cut run/square -o run/scb",
            "fracnet lab scb run/scb -o run/scb_test --material "
            "inputs/materials/lac_du_bonnet_calibrated.toml",
            "```",
            "",
            "<details><summary>one lmp command line per ensemble and test</summary>",
            "",
        )
        seen = set()
        for key, v in runs.items():
            tag = v.get("tag") or key.split("/")[0]
            if (tag, v["test"]) in seen:
                continue
            seen.add((tag, v["test"]))
            self.add(f"* {key}: `{v['command']}`")
        self.add("", "</details>", "")

    def _particles(self, tag: str, test: str, v: dict):
        sp = self.r.get("specimens", {})
        kind = {
            "ucs": "ucs",
            "tension": "ucs",
            "brazilian": "disk",
            "scb": "scb",
            "permeability": "ucs",
        }.get(test)
        return _g(sp, kind, "particles")

    def write(self) -> Path:
        figs = self.make_figures()
        self.header()
        self.specimens(figs)
        self.timestep()
        self.table1(figs)
        self.tension()
        self.toughness(figs)
        self.cracks(figs)
        self.convergence()
        self.quasi_static()
        self.calibration()
        self.open_points()
        self.permeability(figs)
        self.hydraulic_fracture()
        self.timings()
        errs = self.r.get("figure_errors")
        if errs:
            self.add("Figures not produced: " + "; ".join(f"{k}: {v}" for k, v in errs.items()), "")
        self.report.parent.mkdir(parents=True, exist_ok=True)
        self.report.write_text("\n".join(self.lines).rstrip() + "\n")
        return self.report


def _fmt_load(load) -> str:
    if not load:
        return "n/a"
    return ", ".join(f"{x:.2f}" for x in load)


def _ratio(a, b):
    return a / b if _ok(a) and _ok(b) and b else None


def _material_file(tag: str) -> str:
    return {
        "calibrated": "lac_du_bonnet_calibrated.toml",
        "shear": "lac_du_bonnet_shear_calibrated.toml",
    }.get(tag, "lac_du_bonnet.toml")


def write_report(results: dict, report: str | Path, img: str | Path, out: str | Path) -> Path:
    """Write the report and figures; return the report's path."""
    return Report(results, Path(report), Path(img), Path(out)).write()
