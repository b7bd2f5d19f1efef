"""Write ``docs/validation.md`` and its figures from the results of :mod:`fracnet.lab.validate`.

Every number comes from the results dictionary of the run (``validation.json``), from the
run directories it names, from the material files, or from the calibration records
``inputs/materials/*_calibrated.json``.  The words around them are the template
``validation.md.tmpl`` in ``python/fracnet/templates/`` (:mod:`fracnet.templates`): each section
method here computes its formatted values, table rows and verdicts and renders the
section's blocks; statements that depend on a result (a band met or not, a check passed
or not) are computed by the verdict functions of this module (tested in
``tests/python/test_lab_report.py``).  Tables with a column per material are laid out here,
their row labels beside the quantities they show.
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np

from fracnet.paper import DERIVED, DIRECT_OVER_BRAZILIAN, PAPER_PFC, TARGETS
from fracnet.repo import INPUTS
from fracnet.templates import render

#: The template of the report (validation.md.tmpl in python/fracnet/templates/).
TEMPLATE = "validation"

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

    def text(self, block: str, **values: str) -> str:
        """Block ``block`` of the report's template, filled with ``values``."""
        return render(TEMPLATE, block, values)

    def block(self, block: str, **values: str) -> None:
        """Add a block of the template, then a blank line."""
        self.add(self.text(block, **values), "")

    def section(self, block: str, **values: str) -> None:
        """Add the block that opens the next section (its ``${n}`` is the section number)."""
        self.section_no += 1
        self.block(block, n=str(self.section_no), **values)

    def table(self, header: list[str], rows: list[list[str]]) -> None:
        self.add("| " + " | ".join(header) + " |", "|" + "---|" * len(header))
        for row in rows:
            self.add("| " + " | ".join(str(c) for c in row) + " |")
        self.add("")

    def figure(self, path: Path | None, caption: str, **values: str) -> None:
        """The figure at ``path`` with the caption of template block ``caption``, or the note
        that it was not produced."""
        text = self.text(caption, **values)
        if path is None or not Path(path).is_file():
            self.block("figure_missing", caption=text)
            return
        self.figures.append(Path(path))
        self.block("figure", caption=text, path=_rel(Path(path), self.report))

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
        self.block("title", command=str(self.r.get("command", "make validate")))
        if plan.get("name") == "quick":
            self.block("quick_mode")
        failures = self.r.get("failures") or []
        if failures:
            self.block("failures", failures="; ".join(failures))
        self.block(
            "run_table",
            date=str(m.get("date", "n/a")),
            commit=str(m.get("commit", "n/a")),
            cores=str(m.get("cores", "n/a")),
            cpu=str(m.get("cpu", "n/a")),
            load_start=_fmt_load(m.get("load_average_start")),
            load_end=_fmt_load(m.get("load_average_end")),
            os=str(m.get("os", "n/a")),
            python=str(m.get("python", "n/a")),
            lammps=str(m.get("lammps", "n/a")),
            jobs=str(self.r.get("jobs", "n/a")),
            ranks=str(self.r.get("ranks_per_run", "n/a")),
            seeds=str(len(plan.get("seeds") or [])),
            mode=str(plan.get("name", "n/a")),
            stages=", ".join(self.r.get("stages_selected") or []),
            wall_time=_f(self.r.get("wall_time"), 60, 3, "min"),
            cpu_time=_f(_g(self.r, "cpu_time", "children"), 60, 3, "min"),
        )

    def specimens(self, figs) -> None:
        sp = self.r.get("specimens", {})
        rows = []
        # the specimens of the laboratory (an older file's KGD specimens are left out)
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
        self.section("specimens", rows=_rows(rows))
        self.figure(figs.get("specimen"), "caption_specimen")

    def timestep(self) -> None:
        ts = self.r.get("timestep")
        self.section("timestep_heading")
        if not ts:
            self.block("not_run")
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
        self.block("timestep", fraction=f"{frac}", rows=_rows(rows))
        crit = [t["critical_over_stable"] for k in ts.values() for t in k.values()]
        if crit:
            self.block(
                "timestep_check",
                critical_min=f"{min(crit):.2f}",
                critical_max=f"{max(crit):.2f}",
                fraction=f"{frac}",
                limit_min=f"{min(crit) and frac / max(crit):.2f}",
                limit_max=f"{frac / min(crit):.2f}",
            )

    def table1(self, figs) -> None:
        tags = self.tags()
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
        self.section("table1", ratio_tolerance=f"{RATIO_TOLERANCE:.0%}")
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
        self.block("table1_moduli", E_prime_intact=_f(mod.get("E_prime_intact"), GPa, 4))
        for test in ("ucs", "tension", "brazilian"):
            self.figure(figs.get(f"{test}_curves"), f"caption_{test}_curves")

    def tension(self) -> None:
        tags = [t for t in self.tags() if t != "table2"]
        t = tags[0] if tags else None
        sb, sd = (self.mean(t, "brazilian"), self.mean(t, "tension")) if t else (None, None)
        self.section(
            "tension",
            direct_over_brazilian=f"{DIRECT_OVER_BRAZILIAN}",
            derived_tension=f"{DERIVED['tension'][0] / MPa:.2f}",
            derived_tension_band=f"{DERIVED['tension'][1] / MPa:.2f}",
        )
        if _ok(sb) and _ok(sd):
            self.block(
                "tension_measured",
                material=MATERIAL_LABELS[t],
                brazilian=f"{sb / MPa:.2f}",
                brazilian_in_band="inside" if in_band(sb, "brazilian") else "outside",
                direct=f"{sd / MPa:.2f}",
                direct_in_band="inside" if in_band(sd, "tension", DERIVED) else "outside",
                ratio=f"{sd / sb:.2f}",
                direct_over_brazilian=f"{DIRECT_OVER_BRAZILIAN}",
                disk_diameter=_f(_g(self.r, "specimens", "disk", "diameter"), 1e-3, 3),
            )

    def toughness(self, figs) -> None:
        s = _g(self.r, "specimens", "scb") or {}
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
        self.section(
            "toughness",
            radius=_f(s.get("radius"), 1e-3, 3),
            notch=_f(s.get("notch"), 1e-3, 3),
            span=_f(s.get("span"), 1e-3, 3),
            geometry_factor=_f(s.get("geometry_factor"), 1, 4),
            roller_speed=_f(_g(self.r, "plan", "platens", "scb"), 1, 2),
            rows=_rows(rows),
            toughness_band=f"{TARGETS['toughness'][1] / MPa:.2f}",
            characteristic_length=f"{(1.72 / 9.3) ** 2 * 100:.1f}",
            ligament=_f((s.get("radius") or 0) - (s.get("notch") or 0), 1e-2, 2),
        )
        self.figure(figs.get("scb_curves"), "caption_scb_curves")
        for t in tags:
            if t != "table2":  # crack maps are drawn for the calibrated sets only
                self.figure(
                    figs.get(f"{t}_scb_cracks"), "caption_scb_cracks", material=MATERIAL_LABELS[t]
                )

    def cracks(self, figs) -> None:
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
        verdicts = []
        for t in self.tags():
            ok, text = mechanism_verdict(_g(self.ens(t), "cracks"))
            verdict = (
                "the paper's mechanism"
                if ok
                else "**not** the paper's mechanism"
                if ok is not None
                else "n/a"
            )
            verdicts.append(
                self.text(
                    "mechanism_verdict", material=MATERIAL_LABELS[t], census=text, verdict=verdict
                )
            )
        self.section(
            "cracks",
            rows=_rows(rows),
            shear_present=f"{SHEAR_PRESENT:.0%}",
            verdicts="; ".join(verdicts),
            strengths="; ".join(self.grain_boundary_strengths()),
        )
        for t in self.tags():
            if t != "table2":
                self.figure(
                    figs.get(f"{t}_ucs_cracks"), "caption_ucs_cracks", material=MATERIAL_LABELS[t]
                )

    def grain_boundary_strengths(self) -> list[str]:
        """The grain boundaries' cohesion over their tensile strength in each material file:
        the parameter that removes the shear cracks."""
        from fracnet.materials import CALIBRATED, CALIBRATED_SHEAR, DEFAULT_MATERIAL, load_material

        mats = {"table2": load_material(DEFAULT_MATERIAL), "calibrated": load_material(CALIBRATED)}
        if CALIBRATED_SHEAR.is_file():
            mats["shear"] = load_material(CALIBRATED_SHEAR)
        parts = []
        for t, m in mats.items():
            sj = m.smooth_joint
            parts.append(
                self.text(
                    "grain_boundary_strengths",
                    material=MATERIAL_LABELS[t],
                    cohesion=f"{sj.cohesion / MPa:.4g}",
                    tensile_strength=f"{sj.tensile_strength / MPa:.3g}",
                    ratio=f"{sj.cohesion / sj.tensile_strength:.3g}",
                    friction_angle=f"{sj.friction_angle:.3g}",
                )
            )
        return parts

    def convergence(self) -> None:
        self.section("convergence_heading")
        a, b = self.ens("calibrated"), self.ens("calibrated_half_dt")
        if not a or not b:
            self.block("not_run")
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
        self.block(
            "convergence",
            half_fraction=_f(frac and frac / 2, 1, 3),
            dt=_f(dt, 1, 3),
            half_dt=_f(dt and dt / 2, 1, 3),
            rows=_rows(rows),
        )

    def quasi_static(self) -> None:
        self.section("quasi_static_heading")
        a, b = self.ens("calibrated"), self.ens("calibrated_half_rate")
        if not a or not b:
            self.block("not_run")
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
        tolerance = f"{QUASI_STATIC_TOLERANCE:.0%}"
        self.block("quasi_static", tolerance=tolerance, rows=_rows(rows))
        needs = []
        for test, c, n in changes:
            k = runs_to_resolve(c["change"], c["se_change"], n)
            if "unresolved" in quasi_static_verdict(c["change"], c["se_change"]) and k:
                needs.append(
                    self.text("quasi_static_need", test=TEST_LABELS[test], specimens=str(k))
                )
        if needs:
            self.block(
                "quasi_static_needs",
                tolerance=tolerance,
                needs="; ".join(needs),
                specimens=str(changes[0][2]),
            )

    def calibration(self) -> None:
        self.section("calibration_heading")
        for name, tag in (
            ("lac_du_bonnet_calibrated.json", "calibrated"),
            ("lac_du_bonnet_shear_calibrated.json", "shear"),
        ):
            rec = _record(name)
            if not rec:
                self.block("no_record", name=name)
                continue
            self.calibration_record(rec, tag)

    def calibration_record(self, rec: dict, tag: str) -> None:
        k = rec["knobs"]
        self.block(
            "calibration_record",
            material=MATERIAL_LABELS[tag],
            material_file=_material_file(tag),
            command=str(rec["command"]),
            specimens=str(rec.get("specimens")),
            commit=str(rec["commit"]),
            knobs=", ".join(f"{n} {v}" for n, v in k.items() if v is not None),
        )
        if rec.get("note"):
            self.block("calibration_note", note=str(rec["note"]))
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
        changed = [
            [
                f"`{c['field']}`",
                f"{c['table2']:.4g}",
                f"{c['calibrated']:.4g}",
                f"{c['calibrated'] / c['table2']:.4g}",
            ]
            for c in rec["changed"]
        ]
        self.block("calibration_history", history=_rows(rows), changed=_rows(changed))

    def open_points(self) -> None:
        from fracnet.materials import CALIBRATED, DEFAULT_MATERIAL, load_material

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
        self.section("open_points", rows=_rows(rows))
        pb = _g(self.ens("table2_elastic_pb"), "stats", "E", "mean")
        lin = _g(self.ens("table2_elastic_linear"), "stats", "E", "mean")
        if _ok(pb) and _ok(lin):
            self.block(
                "open_points_reference",
                pb=f"{pb / GPa:.3g}",
                linear=f"{lin / GPa:.3g}",
                apart=f"{abs(lin / pb - 1):.0%}",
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
        uts = [
            f"{MATERIAL_LABELS[t]} {TEST_LABELS[x]}: "
            + mean_sd(_g(self.ens(t), "cracks", x, "end", "intra_shear_under_tension"), 1, 2)
            for t in self.tags()
            for x in ("ucs", "tension")
        ]
        self.block("open_points_envelope", rows=_rows(rows), shear_under_tension=", ".join(uts))

    def permeability(self, figs) -> None:
        p = self.r.get("permeability")
        self.section("permeability_heading")
        if not p:
            self.block("permeability_not_measured")
            return
        st = p["stats"]
        lf = _g(st, "length_factor", "mean")
        self.block(
            "permeability",
            pressure_drop=_f(p["pressure_drop"], MPa, 3),
            flow_time=_f(p.get("flow_time"), 1, 3),
            **{
                k: mean_sd(st.get(k), 1, 3)
                for k in (
                    "darcy_fix",
                    "darcy_solve",
                    "eq25",
                    "ratio",
                    "affine",
                    "length_factor",
                    "mean_aperture",
                    "mean_length",
                )
            },
            flux_mismatch=mean_sd(st.get("flux_mismatch"), 1, 2),
            channels=mean_sd(st.get("channels"), 1, 4),
            affine_factor=_f(lf and 2 * lf, 1, 3),
        )
        self.figure(figs.get("permeability"), "caption_permeability")

    def hydraulic_fracture(self) -> None:
        """Where hydraulic fracture is validated (the KGD stage of earlier versions is gone;
        an old ``validation.json`` with a ``kgd`` entry renders without it)."""
        self.section("hydraulic_fracture")

    def timings(self) -> None:
        st = self.r.get("stages", {})
        stages = [[k, v["status"], _f(v["wall_time"], 1, 3, "s")] for k, v in st.items()]
        runs = self.r.get("runs", {})
        groups: dict[tuple[str, str], list[dict]] = {}
        for key, v in runs.items():
            tag = v.get("tag") or key.split("/")[0]
            groups.setdefault((tag, v["test"]), []).append(v)
        rows = []
        for (tag, test), vs in groups.items():
            walls = [v["wall_time"] for v in vs]
            steps = [v["steps"] for v in vs if v.get("steps")]
            parts = [self._particles(test) for v in vs]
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
        commands = []
        seen = set()
        for key, v in runs.items():
            tag = v.get("tag") or key.split("/")[0]
            if (tag, v["test"]) in seen:
                continue
            seen.add((tag, v["test"]))
            commands.append(f"* {key}: `{v['command']}`")
        self.section(
            "timings",
            stages=_rows(stages),
            runs=_rows(rows),
            command=str(self.r.get("command", "")),
            argv=str(self.r.get("argv", "")),
            commands="\n".join(commands),
        )

    def _particles(self, test: str):
        kind = {
            "ucs": "ucs",
            "tension": "ucs",
            "brazilian": "disk",
            "scb": "scb",
            "permeability": "ucs",
        }.get(test)
        return _g(self.r.get("specimens", {}), kind, "particles")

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
            self.block("figure_errors", errors="; ".join(f"{k}: {v}" for k, v in errs.items()))
        self.report.parent.mkdir(parents=True, exist_ok=True)
        self.report.write_text("\n".join(self.lines).rstrip() + "\n")
        return self.report


def _rows(rows: list[list[str]]) -> str:
    """Markdown table rows (the header and the rule are the template's)."""
    return "\n".join("| " + " | ".join(str(c) for c in row) + " |" for row in rows)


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
