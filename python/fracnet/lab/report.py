"""Write ``docs/validation.md`` and its figures from the results of :mod:`fracnet.lab.validate`.

Every number comes from the results dictionary of the run (``validation.json``), from the
run directories it names, from the material files, or from the calibration record
``inputs/materials/lac_du_bonnet_calibrated.json``. The prose around them is fixed text;
statements that depend on a result (a band met or not, a check passed or not) are
computed.
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np

from fracnet.lab.calibrate import PAPER_PFC, TARGETS

MPa, GPa = 1e6, 1e9
RATIO_TOLERANCE = 0.10  # "near 21.5": within 10 %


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


def _band(value, key: str) -> str:
    if value is None:
        return "n/a"
    mean, half = TARGETS[key]
    if half is None:
        ok = abs(value / mean - 1) <= RATIO_TOLERANCE
        return "yes" if ok else "**no**"
    return "yes" if abs(value - mean) <= half else "**no**"


def _sj_zero(material) -> float:
    """c / tan(phi) of the smooth joint: where its bonded shear envelope reaches zero."""
    sj = material.smooth_joint
    return sj.cohesion / math.tan(math.radians(sj.friction_angle))


def _rel(img: Path, report: Path) -> str:
    try:
        return str(img.resolve().relative_to(report.resolve().parent))
    except ValueError:
        return str(img)


class Report:
    def __init__(self, results: dict, report: Path, img: Path, out: Path):
        self.r = results
        self.report = Path(report)
        self.img = Path(img)
        self.out = Path(out)
        self.lines: list[str] = []
        self.figures: list[Path] = []

    # -------------------------------------------------------------- primitives
    def add(self, *lines: str) -> None:
        self.lines.extend(lines)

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

    def lab(self, key: str) -> dict | None:
        return _g(self.r, "lab", key)

    def run_dir(self, key: str) -> Path | None:
        d = _g(self.r, "runs", key, "directory")
        return Path(d) if d else None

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

        spec = self.out / "specimens" / "ucs" / "minerals.png"
        if spec.is_file():
            attempt("specimen", lambda: Path(shutil.copy(spec, self.img / "specimen_ucs.png")))
        for test in ("ucs", "tension", "brazilian"):
            runs = []
            for key, label in (
                (f"table2_{test}", "Table 2 as published"),
                (f"calibrated_{test}", "calibrated"),
                (f"calibrated_{test}_half_rate", "calibrated, half rate"),
            ):
                d = self.run_dir(key)
                if d is not None and (d / "curve.txt").is_file():
                    runs.append((d, test, label))
            if runs:
                attempt(
                    f"{test}_curves",
                    lambda runs=runs, test=test: plots.plot_curves(
                        runs,
                        self.img / f"{test}_curves.png",
                        title={
                            "ucs": "Uniaxial compression",
                            "tension": "Direct tension",
                            "brazilian": "Brazilian (2F/(pi D t))",
                        }[test],
                        lateral=test != "brazilian",
                    ),
                )
        sp = _g(self.r, "specimens", "ucs") or {}
        for key, name in (
            ("calibrated_ucs", "ucs_cracks"),
            ("calibrated_tension", "tension_cracks"),
        ):
            d = self.run_dir(key)
            if d is not None and sp:
                attempt(
                    name,
                    lambda d=d, name=name: plots.plot_crack_map(
                        read_cracks(d / "cracks.dump"),
                        self.img / f"{name}.png",
                        (0.0, sp["width"], 0.0, sp["height"]),
                        title="calibrated, end of the run",
                    ),
                )
        d = self.run_dir("permeability")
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
        k = _g(self.r, "kgd", "kgd")
        d = self.run_dir("kgd")
        if k and d is not None:

            def kgd_fig():
                from fracnet.analysis.kgd import PowerLaw

                fit = None
                if k.get("exponent") is not None and k.get("prefactor") is not None:
                    fit = PowerLaw(k["exponent"], k["prefactor"], 0)
                return plots.plot_kgd_figure(
                    k["t"],
                    k["length"],
                    k["E"],
                    k["nu"],
                    k["mu"],
                    k["Q0"],
                    k["K_IC"],
                    self.img / "kgd.png",
                    fit=fit,
                    fit_from=k.get("fit_from"),
                    title="KGD: half-length from the injection point",
                )

            attempt("kgd", kgd_fig)

            def kgd_hist():
                from fracnet.lab.results import read_curve

                h = read_curve(d / "injection.txt")
                return plots.plot_history(
                    h["time"],
                    h["max_pressure"] / MPa,
                    self.img / "kgd_pressure.png",
                    "maximum pore pressure (MPa)",
                    "KGD injection",
                    y2=h["cracks"],
                    y2label="cracks",
                )

            attempt("kgd_pressure", kgd_hist)
            ks = _g(self.r, "specimens", "kgd") or {}
            if ks:
                attempt(
                    "kgd_cracks",
                    lambda: plots.plot_crack_map(
                        read_cracks(d / "cracks.dump"),
                        self.img / "kgd_cracks.png",
                        (0.0, ks["width"], 0.0, ks["height"]),
                        title="KGD cracks at the end",
                    ),
                )
        return figs

    # -------------------------------------------------------------- sections
    def header(self) -> None:
        m = self.r.get("machine", {})
        plan = self.r.get("plan", {})
        quick = plan.get("name") == "quick"
        self.add(
            "# Validation report: virtual laboratory, calibration, permeability, KGD",
            "",
            "Generated by `" + self.r.get("command", "make validate") + "` "
            "(`fracnet.lab.validate` + `fracnet.lab.report`); do not edit: rerun it. "
            "Every number and figure below comes from that run, except the calibration search, "
            "which is the record written by `fracnet calibrate` "
            "(`inputs/materials/lac_du_bonnet_calibrated.json`). Methods: `docs/lab.md`.",
            "",
        )
        if quick:
            self.add(
                "> **QUICK mode** (`make validate QUICK=1`): small specimens (40 x 100 mm UCS "
                "and tension, D = 50 mm Brazilian disk, 10 x 10 cm KGD) and twice the loading "
                "rates of the full run. The strengths are those of these small specimens: they "
                "are not the calibrated full-size values and need not fall in the bands.",
                "",
            )
        failures = self.r.get("failures") or []
        if failures:
            self.add("**Failed stages:** " + "; ".join(failures), "")
        self.table(
            ["item", "value"],
            [
                ["date", m.get("date", "n/a")],
                ["commit", f"`{m.get('commit', 'n/a')}`"],
                ["machine", f"{m.get('cores', 'n/a')} cores, {m.get('cpu', 'n/a')}"],
                ["load average at start", str(m.get("load_average_start"))],
                ["OS / Python", f"{m.get('os', 'n/a')} / {m.get('python', 'n/a')}"],
                ["LAMMPS", m.get("lammps", "n/a")],
                ["MPI ranks per run", str(_g(self.r, "runs", "table2_ucs", "nprocs") or "n/a")],
                ["mode", plan.get("name", "n/a")],
                ["total wall time", _f(self.r.get("wall_time"), 60, 3, "min")],
            ],
        )

    def specimens(self, figs) -> None:
        sp = self.r.get("specimens", {})
        self.add("## 1. Specimens", "")
        rows = []
        for key, s in sp.items():
            size = (
                f"D = {s['diameter'] * 1e3:.0f} mm"
                if "diameter" in s
                else f"{s['width'] * 1e3:.0f} x {s['height'] * 1e3:.0f} mm"
            )
            rows.append(
                [
                    key,
                    f"`{s['preset']}`",
                    size,
                    str(s["particles"]),
                    str(s["bonds"]),
                    _f(s["grain_boundary_bonds"] / s["bonds"], 1, 2) if s.get("bonds") else "n/a",
                    _f(s.get("porosity"), 1, 3),
                ]
            )
        self.table(
            [
                "specimen",
                "preset",
                "size",
                "particles",
                "bonds",
                "grain-boundary fraction",
                "porosity",
            ],
            rows,
        )
        self.figure(figs.get("specimen"), "UCS specimen (Fig. 11): grains coloured by mineral")

    def table1(self, figs) -> None:
        t2u, t2t, t2b = (
            self.lab("table2_ucs"),
            self.lab("table2_tension"),
            self.lab("table2_brazilian"),
        )
        cu, ct, cb = (
            self.lab("calibrated_ucs"),
            self.lab("calibrated_tension"),
            self.lab("calibrated_brazilian"),
        )

        def ratio(u, t):
            su, st = _g(u, "strength"), _g(t, "strength")
            return su / st if su and st else None

        rows = []
        spec = [
            ("Young's modulus E (GPa)", "E", GPa, "69 +- 5.8", PAPER_PFC["E"] / GPa, "E", cu, t2u),
            ("Poisson's ratio nu", "nu", 1, "0.26 +- 0.04", PAPER_PFC["nu"], "nu", cu, t2u),
            (
                "UCS sigma_c (MPa)",
                "strength",
                MPa,
                "200 +- 22",
                PAPER_PFC["ucs"] / MPa,
                "ucs",
                cu,
                t2u,
            ),
            (
                "tensile strength sigma_t, direct tension (MPa)",
                "strength",
                MPa,
                "9.3 +- 1.3",
                PAPER_PFC["tension"] / MPa,
                "tension",
                ct,
                t2t,
            ),
        ]
        for label, field, scale, exp, paper, band, cal, t2 in spec:
            cv, tv = _g(cal, field), _g(t2, field)
            rows.append(
                [
                    label,
                    exp,
                    _f(paper, 1, 4),
                    _f(tv, scale, 4),
                    _f(cv, scale, 4),
                    _band(tv, band),
                    _band(cv, band),
                ]
            )
        rc, rt = ratio(cu, ct), ratio(t2u, t2t)
        rows.append(
            [
                "ratio sigma_c / sigma_t",
                "21.5",
                _f(PAPER_PFC["ratio"], 1, 3),
                _f(rt, 1, 3),
                _f(rc, 1, 3),
                _band(rt, "ratio"),
                _band(rc, "ratio"),
            ]
        )
        self.add(
            "## 2. Table 1 side by side",
            "",
            "E and nu: plane strain, secant from the start of the compression test to half the "
            "peak (the paper's method), platen strain. sigma_t: the paper's uniaxial (direct) "
            "tension test. Bands: the experimental mean +- its spread; the ratio counts as near "
            f"21.5 within {RATIO_TOLERANCE:.0%}. 'Table 2' is the paper's parameter set run "
            "unchanged on our specimen; 'calibrated' is "
            "`inputs/materials/lac_du_bonnet_calibrated.toml`.",
            "",
        )
        self.table(
            [
                "property",
                "experiment (Martin)",
                "paper PFC-GBM",
                "fracnet, Table 2",
                "fracnet, calibrated",
                "Table 2 in band",
                "calibrated in band",
            ],
            rows,
        )
        extra = [
            [
                "E, nu with the gauge strain (bands at 1/4 and 3/4 height)",
                f"{_f(_g(t2u, 'E_gauge'), GPa, 4)} GPa, {_f(_g(t2u, 'nu_gauge'), 1, 3)}",
                f"{_f(_g(cu, 'E_gauge'), GPa, 4)} GPa, {_f(_g(cu, 'nu_gauge'), 1, 3)}",
            ],
            [
                "E, nu in direct tension (start to half peak)",
                f"{_f(_g(t2t, 'E'), GPa, 4)} GPa, {_f(_g(t2t, 'nu'), 1, 3)}",
                f"{_f(_g(ct, 'E'), GPa, 4)} GPa, {_f(_g(ct, 'nu'), 1, 3)}",
            ],
            [
                "Brazilian tensile strength 2 F_max / (pi D t) (MPa)",
                _f(_g(t2b, "strength"), MPa, 4),
                _f(_g(cb, "strength"), MPa, 4),
            ],
            [
                "direct / Brazilian (crystalline rock: about 0.77)",
                _f(ratio(t2t, t2b), 1, 3),
                _f(ratio(ct, cb), 1, 3),
            ],
            [
                "axial strain at the UCS peak",
                _f(_g(t2u, "strain_at_peak"), 1, 3),
                _f(_g(cu, "strain_at_peak"), 1, 3),
            ],
            [
                "post-peak drop reached (UCS / tension / Brazilian)",
                " / ".join(str(_g(x, "post_peak")) for x in (t2u, t2t, t2b)),
                " / ".join(str(_g(x, "post_peak")) for x in (cu, ct, cb)),
            ],
        ]
        self.table(["further measurements", "Table 2", "calibrated"], extra)
        self.figure(
            figs.get("ucs_curves"),
            "Uniaxial compression: axial stress against axial (solid) and lateral (dashed) strain",
        )
        self.figure(figs.get("tension_curves"), "Direct tension through gripped platens")
        self.figure(
            figs.get("brazilian_curves"), "Brazilian test: 2F/(pi D t) against platen strain"
        )

    def cracks(self, figs) -> None:
        self.add(
            "## 3. Cracks by mode and kind",
            "",
            "Counts of broken bonds at the peak and at the end of each run (the end is "
            "post-peak: the runs stop when the stress has fallen to 0.8 of the peak, 0.3 for "
            "the Brazilian test). intra = parallel bond inside a grain, boundary = smooth joint "
            "between grains. 'intra shear under tension': parallel bonds that failed in the "
            "shear mode while their normal stress was tensile (open point b).",
            "",
        )
        rows = []
        for key, label in (
            ("table2_ucs", "Table 2, UCS"),
            ("table2_tension", "Table 2, tension"),
            ("table2_brazilian", "Table 2, Brazilian"),
            ("calibrated_ucs", "calibrated, UCS"),
            ("calibrated_tension", "calibrated, tension"),
            ("calibrated_brazilian", "calibrated, Brazilian"),
        ):
            r = self.lab(key) or {}
            for when, c in (
                ("peak", r.get("cracks_at_peak") or {}),
                ("end", r.get("cracks_final") or {}),
            ):
                rows.append(
                    [
                        label,
                        when,
                        c.get("total", "n/a"),
                        c.get("boundary_tensile", "n/a"),
                        c.get("boundary_shear", "n/a"),
                        c.get("intra_tensile", "n/a"),
                        c.get("intra_shear", "n/a"),
                        c.get("intra_shear_under_tension", "n/a"),
                    ]
                )
        self.table(
            [
                "run",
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
        self.figure(
            figs.get("ucs_cracks"),
            "Calibrated UCS test, cracks at the end (post-peak, "
            "about 0.8 of the peak; cf. Fig. 12b)",
        )
        self.figure(figs.get("tension_cracks"), "Calibrated direct tension test, cracks at the end")

    def quasi_static(self) -> None:
        plan = self.r.get("plan", {})
        self.add(
            "## 4. Quasi-static loading",
            "",
            "Each calibrated test again at half the platen (grip) speed; the criterion is a "
            "change of the peak below 2 %.",
            "",
        )
        rows = []
        for test, rate in (
            ("ucs", plan.get("ucs_platen")),
            ("tension", plan.get("tension_platen")),
            ("brazilian", plan.get("brazilian_platen")),
        ):
            a, b = self.lab(f"calibrated_{test}"), self.lab(f"calibrated_{test}_half_rate")
            pa, pb = _g(a, "strength"), _g(b, "strength")
            change = (pb / pa - 1) if pa and pb else None
            rows.append(
                [
                    test,
                    f"{rate} m/s",
                    _f(pa, MPa, 4),
                    _f(pb, MPa, 4),
                    _f(change * 100 if change is not None else None, 1, 2, "%"),
                    ("yes" if abs(change) < 0.02 else "**no**") if change is not None else "n/a",
                ]
            )
        a, b = self.lab("calibrated_ucs"), self.lab("calibrated_ucs_half_dt")
        if b:
            pa, pb = _g(a, "strength"), _g(b, "strength")
            change = (pb / pa - 1) if pa and pb else None
            rows.append(
                [
                    "ucs, half the time step",
                    f"dt {plan.get('dt')} -> {0.5 * plan.get('dt', 0)} s",
                    _f(pa, MPa, 4),
                    _f(pb, MPa, 4),
                    _f(change * 100 if change is not None else None, 1, 2, "%"),
                    "(reference)",
                ]
            )
        self.table(
            ["test", "speed of each platen", "peak (MPa)", "peak at half (MPa)", "change", "< 2 %"],
            rows,
        )
        self.add(
            "The Brazilian peak is set by where the first crack runs after local crushing under "
            "the flat platens (a coarse disk: about 38 particles across D = 100 mm); it varies "
            "by about 10 % between equivalent runs (docs/lab.md), so its rate check measures "
            "that scatter rather than inertia. The half-time-step row shows the scatter of a "
            "UCS peak between runs that differ only in round-off-level detail.",
            "",
        )

    def calibration(self) -> None:
        rec_path = (
            Path(__file__).resolve().parents[3]
            / "inputs"
            / "materials"
            / ("lac_du_bonnet_calibrated.json")
        )
        self.add("## 5. Calibration", "")
        if not rec_path.is_file():
            self.add("*(no calibration record found)*", "")
            return
        rec = json.loads(rec_path.read_text())
        k = rec["knobs"]
        self.add(
            "Procedure (`fracnet calibrate`, docs/lab.md): four knobs that keep Table 2's "
            "structure -- a common factor on every contact and parallel-bond modulus (E), one "
            "normal-to-shear stiffness ratio for particles and bonds (nu), a factor on the "
            "smooth-joint tensile strength (tension) and a common factor on the parallel-bond "
            "strengths and the smooth-joint cohesion (UCS) -- solved for the Table 1 means "
            "(E, nu, UCS, T) by Broyden's method from Table 2, each evaluation a full UCS and "
            "direct-tension test measured as in section 2.",
            "",
            f"Command: `{rec['command']}` on specimen {rec['specimen']} (commit "
            f"`{rec['commit']}`).",
            "",
            f"Result: modulus factor {k['modulus_scale']}, stiffness ratio "
            f"{k['stiffness_ratio']}, smooth-joint tensile strength factor "
            f"{k['sj_tensile_scale']}, strength factor {k['strength_scale']}.",
            "",
        )
        rows = []
        for i, ev in enumerate(rec["history"], 1):
            kn, v = ev["knobs"], ev["values"]
            rows.append(
                [
                    str(i),
                    str(kn["modulus_scale"]),
                    str(kn["stiffness_ratio"]),
                    str(kn["sj_tensile_scale"]),
                    str(kn["strength_scale"]),
                    _f(v.get("E"), GPa, 4),
                    _f(v.get("nu"), 1, 3),
                    _f(v.get("ucs"), MPa, 4),
                    _f(v.get("tension"), MPa, 3),
                    _f(v.get("ratio"), 1, 3),
                    _f(ev.get("wall_time"), 1, 3, "s"),
                ]
            )
        self.add("Search history (every evaluation):", "")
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
                "T (MPa)",
                "UCS/T",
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
        from fracnet.lab.validate import CALIBRATED
        from fracnet.materials import load_material

        self.add("## 6. Open points of the bond model", "")
        rows = []
        for tag in ("table2", "calibrated"):
            for ref in ("pb", "linear"):
                e = self.lab(f"{tag}_elastic_{ref}")
                rows.append([tag, ref, _f(_g(e, "E"), GPa, 4), _f(_g(e, "nu"), 1, 3)])
        self.add(
            "**(a) What the smooth-joint stiffness factors (0.65) multiply.** Intact elastic "
            "response (bonds unbreakable, compression to a platen strain of 4e-4), with the "
            "factors applied to the parallel-bond stiffness (`pb`, our default) or to the "
            "linear contact stiffness (`linear`):",
            "",
        )
        self.table(["material", "reference", "E intact (GPa)", "nu intact"], rows)
        pb, lin = self.lab("table2_elastic_pb"), self.lab("table2_elastic_linear")
        if pb and lin and pb.get("E") and lin.get("E"):
            self.add(
                f"With Table 2 as published neither reading comes near the paper's E = 66.2 GPa, "
                f"nu = 0.24: `pb` gives {_f(pb['E'], GPa, 3)} GPa / {_f(pb['nu'], 1, 2)}, "
                f"`linear` {_f(lin['E'], GPa, 3)} GPa / {_f(lin['nu'], 1, 2)}; the two "
                f"differ by {_f(abs(lin['E'] / pb['E'] - 1) * 100, 1, 2)} % in E and hardly in "
                "nu, far less than the gap to Table 1, which comes from the packing (about 4 "
                "bonds per particle, grain boundaries as half of all bonds) rather than from "
                "this choice. The published values therefore cannot settle the reading; we "
                "keep `pb` (the default of `fracnet.bonds`, which every deck and the material "
                "format use) and calibrated with it: the calibrated moduli absorb the "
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
        mats = {}
        try:
            from fracnet.materials import DEFAULT_MATERIAL

            mats = {
                "Table 2": load_material(DEFAULT_MATERIAL),
                "calibrated": load_material(CALIBRATED),
            }
        except ValueError:
            pass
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
        n_uts = [
            (key, _g(self.lab(key), "cracks_final", "intra_shear_under_tension"))
            for key in ("table2_ucs", "table2_tension", "calibrated_ucs", "calibrated_tension")
        ]
        intra = [
            (key, _g(self.lab(key), "cracks_final", "intra"))
            for key in ("table2_ucs", "table2_tension", "calibrated_ucs", "calibrated_tension")
        ]
        self.add(
            "The calibration scales cohesion and tensile strength by the same factor, so the "
            "property persists. In the laboratory runs it hardly matters: intra-grain cracks "
            "are few ("
            + ", ".join(f"{k}: {v}" for k, v in intra)
            + " at the end) and those that failed in shear under tension number "
            + ", ".join(f"{k}: {v}" for k, v in n_uts)
            + ". Tension is carried by the grain boundaries, whose envelope stays positive up "
            "to c/tan(phi) = "
            + ", ".join(f"{_f(_sj_zero(m), MPa, 3)} MPa ({t})" for t, m in mats.items())
            + ", far above their tensile strength. We did not add a tension cut-off to the "
            "shear envelope (it is not in Table 2's model).",
            "",
        )
        ct, cb = self.lab("calibrated_tension"), self.lab("calibrated_brazilian")
        st, sb = _g(ct, "strength"), _g(cb, "strength")
        self.add(
            "**(c) Which tensile strength 9.3 MPa is.** Martin's 9.3 +- 1.3 MPa is a Brazilian "
            "(indirect) strength (physics-notes); the paper compared its *direct* tension "
            "test with it (Table 1, Sect. 3.2). To reproduce Table 1 we do the same: the "
            "calibration targets the direct-tension strength. Physically, direct tension of "
            "crystalline rock is about 0.77 x Brazilian, i.e. about 7.2 MPa for this granite, "
            "outside the 9.3 +- 1.3 band. Our calibrated set gives direct "
            f"{_f(st, MPa, 3)} MPa and Brazilian {_f(sb, MPa, 3)} MPa (direct/Brazilian "
            f"{_f(st / sb if st and sb else None, 1, 2)}): the disk model does not reproduce "
            "the rock's direct/Brazilian ratio, a known limit of flat-platen Brazilian tests on "
            "coarse bonded-disk specimens (section 4).",
            "",
        )

    def permeability(self, figs) -> None:
        p = self.r.get("permeability")
        self.add("## 7. Permeability of the intact specimen", "")
        if not p:
            self.add("*(not measured: see failed stages)*", "")
            return
        self.add(
            "Same UCS specimen, calibrated material (hydraulic parameters of Table 2: a0 = 5e-7 "
            "m, F0 = 1e4 N/m, mu = 1e-3 Pa s, Kf = 6.5 GPa), particles fixed (no integrator), "
            "`fix pore/network` with the pores of the `left` set at "
            f"{_f(p['pressure_drop'], MPa, 3)} MPa and of the `right` set at 0 "
            f"(`scheme explicit`, `dt auto 0.5`), {_f(p['flow_time'], 1, 3)} s of flow.",
            "",
        )
        self.table(
            ["quantity", "value"],
            [
                [
                    "Eq. 25, k_p = sum L w^3 / (12 V), fix's apertures and lengths at the start",
                    _f(p["eq25"], 1, 3, "m^2"),
                ],
                ["paper, Eq. 25", "1.02e-17 m^2"],
                ["Darcy, steady flux of fix pore/network", _f(p["darcy_fix"], 1, 3, "m^2")],
                [
                    "Darcy, direct steady solve of the same network",
                    _f(p["darcy_solve"], 1, 3, "m^2"),
                ],
                ["Eq. 25 / Darcy", _f(p["ratio"], 1, 3)],
                [
                    "steady flux q (fix / solve)",
                    f"{_f(p['flux_fix'], 1, 4)} / {_f(p['flux_solve'], 1, 4)} m^2/s",
                ],
                ["inflow - outflow mismatch at the end (steadiness)", _f(p["flux_mismatch"], 1, 2)],
                [
                    "flow length L (between the mean pore centres of the two sets), width W",
                    f"{_f(p['length'], 1, 4)} m, {_f(p['width'], 1, 4)} m",
                ],
                [
                    "channels, mean aperture, mean length",
                    f"{p['channels']}, {_f(p['mean_aperture'], 1, 3)} m, "
                    f"{_f(p['mean_length'], 1, 3)} m",
                ],
                [
                    "affine (lattice-like) estimate sum a^3 b^2 / (24 L V)",
                    _f(p.get("affine"), 1, 3, "m^2"),
                ],
                ["factor (L/b)^2, channel-weighted", _f(p.get("length_factor"), 1, 3)],
            ],
        )
        two_lb = 2 * p["length_factor"] if p.get("length_factor") else None
        nonaffine = p["affine"] / p["darcy_fix"] if p.get("affine") else None
        self.add(
            "Why Eq. 25 exceeds the Darcy value: Eq. 25 adds every channel's conductance "
            "times its full length, as if all channels were aligned with the pressure gradient "
            "and the fluid crossed a distance L per channel. In 2D only the component along the "
            "gradient carries flow (directional average: factor 2), and the fluid moves between "
            "pore centres, a distance b across each channel, shorter than the cubic-law length "
            "L = the particle-centre distance (factor (L/b)^2; 3 on a triangular lattice, "
            "giving the factor 6 of docs/analysis.md). On this random network the affine "
            f"estimate gives 2 x (L/b)^2 = {_f(two_lb, 1, 3)}; "
            f"the measured ratio {_f(p['ratio'], 1, 3)} also contains the non-affine part "
            f"(affine estimate / Darcy = {_f(nonaffine, 1, 3)}). "
            "The paper's 1.02e-17 m^2 is an Eq. 25 number; ours is the same quantity on our "
            "specimen.",
            "",
        )
        self.figure(
            figs.get("permeability"),
            "Darcy test: fluxes out of the inlet and into the "
            "outlet set approach the same steady value",
        )

    def kgd(self, figs) -> None:
        k = _g(self.r, "kgd", "kgd")
        self.add("## 8. KGD hydraulic fracture", "")
        if not k:
            self.add("*(not run: see failed stages)*", "")
            return
        ks = _g(self.r, "specimens", "kgd") or {}
        from fracnet.analysis.kgd import plane_strain_modulus

        Ep = plane_strain_modulus(k["E"], k["nu"])
        self.add(
            f"Specimen {_f(ks.get('width'), 0.01, 3)} x {_f(ks.get('height'), 0.01, 3)} cm with "
            "one horizontal 2 cm flaw at the centre, the full domain (both wings; no half "
            f"symmetry). Injection at the constant **total** rate Q0 = {_f(k['Q0'], 1, 3)} "
            "m^2/s per metre into the flaw pores (the paper's q'), `fix pore/network` with "
            "`scheme limited 0.5`, `every 10`, Table 2's hydraulic parameters and Eq. 12 as "
            f"published (`volume_change no`); 1 MPa servo confinement on all sides; densities "
            f"x {_f(k['density_scale'], 1, 3)} with dt = {_f(k['dt'], 1, 2)} s (mass scaling, "
            "docs/lab.md). The closed forms use the calibrated specimen's measured "
            f"E = {_f(k['E'], GPa, 3)} GPa, nu = {_f(k['nu'], 1, 3)} (E' = {_f(Ep, GPa, 3)} GPa), "
            f"mu = {_f(k['mu'], 1, 2)} Pa s, K_IC = {_f(k['K_IC'], MPa, 3)} MPa m^0.5: "
            f"dimensionless toughness K = {_f(k['dimensionless_toughness'], 1, 3)}. The "
            "half-length is the crack trajectory from each flaw tip (cracks linked within "
            "3.2 mean radii), averaged over the two tips, plus the flaw half-length (1 cm): "
            "measured from the injection point.",
            "",
        )
        self.table(
            ["quantity", "value"],
            [
                ["first crack (breakdown) after", _f(k["breakdown_time"], 1, 3, "s")],
                [
                    "max pore pressure before it / overall",
                    f"{_f(k['breakdown_pressure'], MPa, 3)} / {_f(k['peak_pressure'], MPa, 3)} MPa",
                ],
                [
                    "end of the run",
                    f"{_f(k['t_end'], 1, 3)} s"
                    + (" (the fracture reached the edge zone)" if k.get("stopped_at_edge") else ""),
                ],
                ["cracks", str(k["cracks"])],
                ["half-length at the end", _f(k["l_end"], 1, 3, "m")],
                [
                    "fitted exponent n of l = A t^n (t >= " + _f(k["fit_from"], 1, 3) + " s)",
                    _f(k["exponent"], 1, 3) + " (KGD: 2/3)",
                ],
                ["l / l(M-vertex) at the end", _f(k["ratio_m"], 1, 3)],
                ["l / l(K-vertex) at the end", _f(k["ratio_k"], 1, 3)],
                ["l / l(paper Eq. 26, C = 0.539, E')", _f(k["ratio_c539"], 1, 3)],
                ["l / l(paper Eq. 26, C = 0.515, E')", _f(k["ratio_c515"], 1, 3)],
            ],
        )
        self.figure(
            figs.get("kgd"),
            "Fracture half-length against time with the M-vertex, the "
            "K-vertex and the paper's Eq. 26 (C = 0.539, 0.515) as published",
        )
        self.figure(
            figs.get("kgd_pressure"), "Maximum pore pressure and crack count during the injection"
        )
        self.figure(figs.get("kgd_cracks"), "KGD cracks at the end of the run")
        exp = k.get("exponent")
        if exp is not None and math.isfinite(exp):
            verdict = (
                "close to the 2/3 of both vertices"
                if abs(exp - 2 / 3) < 0.15
                else "not the 2/3 of the KGD solutions"
            )
            self.add(
                f"The fitted exponent {exp:.2f} is {verdict}. In this model the pressure builds up "
                f"in the flaw until the first bonds break ({_f(k['breakdown_pressure'], MPa, 3)} "
                "MPa), and the fluid stored by compressibility in the pores (Eq. 12 without the "
                "pore-area change) does not have to fill the opening fracture, so once it grows "
                "nothing ties its length to the injected volume as in the KGD solutions. The "
                "paper tuned a_c0 and m against this benchmark; we kept Table 2's values.",
                "",
            )
        ms = {key: v for key, v in (_g(self.r, "kgd") or {}).items() if key.startswith("kgd_small")}
        if ms:
            self.add(
                "Mass-scaling check on the small KGD specimen (10 x 10 cm): real densities with "
                "dt = 1e-7 s against densities x 100 with dt = 1e-6 s.",
                "",
            )
            self.table(
                [
                    "run",
                    "breakdown (s)",
                    "p before breakdown (MPa)",
                    "peak p (MPa)",
                    "t end (s)",
                    "l end (m)",
                    "cracks",
                    "exponent",
                ],
                [
                    [
                        key,
                        _f(v["breakdown_time"], 1, 3),
                        _f(v["breakdown_pressure"], MPa, 3),
                        _f(v["peak_pressure"], MPa, 3),
                        _f(v["t_end"], 1, 3),
                        _f(v["l_end"], 1, 3),
                        str(v["cracks"]),
                        _f(v["exponent"], 1, 3),
                    ]
                    for key, v in sorted(ms.items())
                ],
            )

    def timings(self) -> None:
        self.add("## 9. Timings and commands", "")
        st = self.r.get("stages", {})
        self.table(
            ["stage", "status", "wall time"],
            [[k, v["status"], _f(v["wall_time"], 1, 3, "s")] for k, v in st.items()],
        )
        runs = self.r.get("runs", {})
        self.table(
            ["run", "test", "ranks", "steps", "wall time", "us per particle-step"],
            [
                [
                    key,
                    v["test"],
                    str(v["nprocs"]),
                    str(v.get("steps")),
                    _f(v["wall_time"], 1, 3, "s"),
                    self._cost(key, v),
                ]
                for key, v in runs.items()
            ],
        )
        self.add(
            "Commands: `" + self.r.get("command", "") + "` runs `" + self.r.get("argv", "") + "`. "
            "Each run directory holds `command.txt` with its `lmp` command line; to repeat a "
            "test by hand, e.g. the calibrated UCS test:",
            "",
            "```",
            "fracnet specimen inputs/lab/ucs_specimen.toml -o run/ucs",
            "fracnet lab ucs run/ucs -o run/ucs_test --material "
            "inputs/materials/lac_du_bonnet_calibrated.toml --np 2",
            "# by hand (Table 2 through the generator's coefficients.in):",
            "cd run/ucs && lmp -in ../../inputs/lab/ucs.in",
            "```",
            "",
            "<details><summary>lmp command lines of this run</summary>",
            "",
        )
        for key, v in runs.items():
            self.add(f"* {key}: `{v['command']}`")
        self.add("", "</details>", "")

    def _cost(self, key: str, v: dict) -> str:
        steps = v.get("steps")
        test = v["test"]
        sp = self.r.get("specimens", {})
        if test == "brazilian":
            spec = "disk"
        elif key.startswith("kgd_small"):
            spec = "kgd_small"
        elif test == "kgd":
            spec = "kgd"
        else:
            spec = "ucs"
        n = _g(sp, spec, "particles")
        if not steps or not n or test == "permeability":
            return "n/a"
        return _f(v["wall_time"] * v["nprocs"] / (steps * n) * 1e6, 1, 3)

    def write(self) -> Path:
        figs = self.make_figures()
        self.header()
        self.specimens(figs)
        self.table1(figs)
        self.cracks(figs)
        self.quasi_static()
        self.calibration()
        self.open_points()
        self.permeability(figs)
        self.kgd(figs)
        self.timings()
        errs = self.r.get("figure_errors")
        if errs:
            self.add("Figures not produced: " + "; ".join(f"{k}: {v}" for k, v in errs.items()), "")
        self.report.parent.mkdir(parents=True, exist_ok=True)
        self.report.write_text("\n".join(self.lines).rstrip() + "\n")
        return self.report


def write_report(results: dict, report: str | Path, img: str | Path, out: str | Path) -> Path:
    """Write the report and figures; return the report's path."""
    return Report(results, Path(report), Path(img), Path(out)).write()
