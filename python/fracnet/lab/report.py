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
DIRECT_OVER_BRAZILIAN = 0.77  # crystalline rock (Nicksiar & Martin 2013, physics-notes)
QUASI_STATIC_TOLERANCE = 0.02  # halving the loading rate changes the peak by less
KGD_EXPONENT_TOLERANCE = 0.15  # a fitted KGD exponent this close to 2/3 counts as 2/3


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


def quasi_static_verdict(
    test: str, change: float, change1: float | None, scatter: float | None
) -> str:
    """One sentence on the half-speed check of ``test``: relative peak changes at half
    speed on the reference ranks (``change``) and on one rank (``change1``), and the
    round-off scatter (one rank against the reference ranks at the reference speed)."""
    tol = QUASI_STATIC_TOLERANCE
    both = [c for c in (change, change1) if c is not None]
    if all(abs(c) < tol for c in both):
        values = ", ".join(f"{c:+.1%}" for c in both)
        return f"{test}: the half-speed change is within {tol:.0%} ({values})."
    same_sign = len(both) == 2 and change * change1 > 0
    above = scatter is not None and all(abs(c) > max(abs(scatter), tol) for c in both)
    if same_sign and above:
        return (
            f"{test}: both estimates of the half-speed change ({change:+.1%}, {change1:+.1%}) "
            f"exceed the {tol:.0%} criterion and the round-off scatter ({scatter:+.1%}): the "
            "test is rate dependent at this speed, the criterion is not met."
        )
    return (
        f"{test}: the half-speed changes ({', '.join(f'{c:+.1%}' for c in both)}) are not "
        f"consistently beyond the round-off scatter"
        + (f" ({scatter:+.1%})" if scatter is not None else "")
        + f": these runs cannot show whether a {tol:.0%} rate effect exists; the criterion is "
        "not met as stated."
    )


def lefm_breakdown(k: dict) -> float | None:
    """Pressure that makes a straight crack of the flaw's length grow under the confinement:
    sigma_conf + K_IC / (pi a)^(1/2), a = flaw half-length (Griffith, uniform pressure)."""
    try:
        a = 0.5 * float(k["flaw_length"])
        return float(k["confinement"]) + float(k["K_IC"]) / math.sqrt(math.pi * a)
    except (KeyError, TypeError, ValueError):
        return None


def stop_fractions(settings: dict) -> str:
    """'0.8 of the peak in every test' or the per-test fractions of the post-peak stop."""
    posts = {t: _g(settings, t, "post") for t in ("ucs", "tension", "brazilian")}
    if len(set(posts.values())) == 1:
        return f"{next(iter(posts.values()))} of the peak in every test"
    return ", ".join(f"{v} of the peak ({t})" for t, v in posts.items())


def apparent_toughness(k: dict) -> float | None:
    """K = (p_break - sigma_conf) (pi a)^(1/2): the toughness the breakdown pressure implies
    for a straight crack of the flaw's length (the inverse of :func:`lefm_breakdown`)."""
    try:
        a = 0.5 * float(k["flaw_length"])
        return (float(k["breakdown_pressure"]) - float(k["confinement"])) * math.sqrt(math.pi * a)
    except (KeyError, TypeError, ValueError):
        return None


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
        self._kgd_figures(figs, attempt)
        return figs

    def kgd_variants(self) -> list[tuple[str, dict]]:
        """The KGD runs of the injection specimen, Eq. 12 as published first."""
        from fracnet.lab.validate import KGD_VARIANTS

        out = []
        for v in KGD_VARIANTS:
            k = _g(self.r, "kgd", v.key)
            if k and not v.probe:
                out.append((v.key, k))
        return out

    @staticmethod
    def kgd_label(k: dict) -> str:
        vc = k.get("volume_change", "no")
        name = "Eq. 12 as published" if vc == "no" else "with the pore-volume change"
        return (
            f"{name} (volume_change {vc}, every {k.get('fluid_every')}, m = {k.get('expansion')})"
        )

    def _kgd_figures(self, figs: dict, attempt) -> None:
        from fracnet.lab import plots
        from fracnet.lab.results import read_cracks, read_curve

        variants = [(key, k, self.run_dir(key)) for key, k in self.kgd_variants()]
        variants = [(key, k, d) for key, k, d in variants if d is not None]
        if not variants:
            return
        first = variants[0][1]

        def kgd_fig():
            from fracnet.analysis.kgd import PowerLaw

            series = []
            for _, k, _ in variants:
                fit = None
                if k.get("exponent") is not None and k.get("prefactor") is not None:
                    fit = PowerLaw(k["exponent"], k["prefactor"], 0)
                series.append(
                    {
                        "t": k["t"],
                        "length": k["length"],
                        "label": self.kgd_label(k),
                        "fit": fit,
                        "fit_from": k.get("fit_from"),
                    }
                )
            return plots.plot_kgd_figure(
                series,
                first["E"],
                first["nu"],
                first["mu"],
                first["Q0"],
                first["K_IC"],
                self.img / "kgd.png",
                title="KGD: half-length from the injection point",
            )

        attempt("kgd", kgd_fig)

        def kgd_hist():
            series = []
            for _, k, d in variants:
                h = read_curve(d / "injection.txt")
                series.append(
                    {
                        "t": h["time"],
                        "y": h["max_pressure"] / MPa,
                        "y2": h["cracks"],
                        "label": self.kgd_label(k),
                    }
                )
            return plots.plot_histories(
                series,
                self.img / "kgd_pressure.png",
                "maximum pore pressure (MPa), solid",
                "KGD injection",
                y2label="cracks, dashed",
            )

        attempt("kgd_pressure", kgd_hist)
        ks = _g(self.r, "specimens", "kgd") or {}
        if ks:
            for key, k, d in variants:
                attempt(
                    f"{key}_cracks",
                    lambda d=d, key=key, k=k: plots.plot_crack_map(
                        read_cracks(d / "cracks.dump"),
                        self.img / f"{key}_cracks.png",
                        (0.0, ks["width"], 0.0, ks["height"]),
                        title=f"KGD cracks at the end, volume_change {k.get('volume_change')}",
                    ),
                )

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
            sp = self.r.get("specimens", {})

            def size(key):
                s = sp.get(key) or {}
                if "diameter" in s:
                    return f"D = {s['diameter'] * 1e3:.0f} mm"
                if "width" in s:
                    return f"{s['width'] * 1e3:.0f} x {s['height'] * 1e3:.0f} mm"
                return "n/a"

            self.add(
                f"> **QUICK mode** (`make validate QUICK=1`): small specimens ({size('ucs')} "
                f"UCS and tension, {size('disk')} Brazilian disk, {size('kgd')} KGD) and "
                "faster loading than the full run (section 4). The strengths are those of these "
                "small specimens: they are not the calibrated full-size values and need not "
                "fall in the bands.",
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
                f"direct / Brazilian (crystalline rock: about {DIRECT_OVER_BRAZILIAN})",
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
            "post-peak: the runs stop when the stress has fallen to "
            + stop_fractions(self.r.get("settings") or {})
            + "). "
            "intra = parallel bond inside a grain, boundary = smooth joint "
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
            "Calibrated UCS test, cracks at the end (post-peak; cf. Fig. 12b)",
        )
        self.figure(figs.get("tension_cracks"), "Calibrated direct tension test, cracks at the end")

    def quasi_static(self) -> None:
        plan = self.r.get("plan", {})
        ranks = _g(self.r, "runs", "calibrated_ucs", "nprocs") or "n/a"
        self.add(
            "## 4. Quasi-static loading",
            "",
            "Each calibrated test again at half the platen (grip) speed; the criterion is a "
            f"change of the peak below {QUASI_STATIC_TOLERANCE:.0%}. Bonded-disk failure is a "
            "cascade, so a peak also moves when nothing but round-off changes: the pair of runs "
            f"(reference and half speed, {ranks} MPI ranks) is repeated on one rank, which "
            "differs from it by the order of the force sums only. The change between the "
            "reference runs on 1 and on the reference number of ranks is the scatter; the "
            "one-rank pair gives a second estimate of the rate effect.",
            "",
        )
        rows = []
        verdicts = []

        def pct(x):
            return _f(None if x is None else x * 100, 1, 2, "%")

        for test, rate in (
            ("ucs", plan.get("ucs_platen")),
            ("tension", plan.get("tension_platen")),
            ("brazilian", plan.get("brazilian_platen")),
        ):
            pa = _g(self.lab(f"calibrated_{test}"), "strength")
            ph = _g(self.lab(f"calibrated_{test}_half_rate"), "strength")
            p1 = _g(self.lab(f"calibrated_{test}_np1"), "strength")
            ph1 = _g(self.lab(f"calibrated_{test}_half_rate_np1"), "strength")
            change = (ph / pa - 1) if pa and ph else None
            change1 = (ph1 / p1 - 1) if p1 and ph1 else None
            scatter = (p1 / pa - 1) if pa and p1 else None
            ok = None if change is None else abs(change) < QUASI_STATIC_TOLERANCE
            rows.append(
                [
                    test,
                    f"{rate} m/s",
                    _f(pa, MPa, 4),
                    _f(ph, MPa, 4),
                    pct(change),
                    "n/a" if ok is None else ("yes" if ok else "**no**"),
                    f"{_f(p1, MPa, 4)} / {_f(ph1, MPa, 4)}",
                    pct(change1),
                    pct(scatter),
                ]
            )
            verdicts.append((test, change, change1, scatter))
        self.table(
            [
                "test",
                "speed of each platen",
                "peak (MPa)",
                "peak at half speed (MPa)",
                "change",
                f"< {QUASI_STATIC_TOLERANCE:.0%}",
                "1 rank: peak / at half speed (MPa)",
                "1 rank: change",
                "scatter (1 rank vs reference)",
            ],
            rows,
        )
        text = [quasi_static_verdict(*v) for v in verdicts if v[1] is not None]
        a, b = self.lab("calibrated_ucs"), self.lab("calibrated_ucs_half_dt")
        if b:
            pa, pb = _g(a, "strength"), _g(b, "strength")
            scatter = verdicts[0][3] if verdicts else None
            if pa and pb:
                change = pb / pa - 1
                text.append(
                    f"Time step: the UCS at dt = {0.5 * plan.get('dt', 0):g} s instead of "
                    f"{plan.get('dt')} s peaks at {pb / MPa:.4g} MPa ({change:+.1%})"
                    + (
                        f", {'more' if abs(change) > abs(scatter) else 'less'} than the "
                        f"round-off scatter ({scatter:+.1%})"
                        if scatter is not None
                        else ""
                    )
                    + "; one run each cannot tell a time-step effect from a scatter wider "
                    "than one pair of runs shows."
                )
        disk = _g(self.r, "specimens", "disk") or {}
        braz = _g(self.r, "specimens", "brazilian") or {}
        if disk.get("diameter") and braz.get("radius_mean"):
            text.append(
                f"The Brazilian disk is coarse: {disk['particles']} particles, about "
                f"{disk['diameter'] / (2 * braz['radius_mean']):.0f} particle diameters across "
                f"D = {disk['diameter'] * 1e3:.0f} mm, loaded through glued pole caps (jaws)."
            )
        if text:
            self.add(" ".join(text), "")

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
        su = _g(self.r, "specimens", "ucs") or {}
        coord = 2 * su["bonds"] / su["particles"] if su.get("particles") else None
        gbf = su["grain_boundary_bonds"] / su["bonds"] if su.get("bonds") else None
        if pb and lin and pb.get("E") and lin.get("E"):
            self.add(
                f"With Table 2 as published neither reading comes near the paper's E = 66.2 GPa, "
                f"nu = 0.24: `pb` gives {_f(pb['E'], GPa, 3)} GPa / {_f(pb['nu'], 1, 2)}, "
                f"`linear` {_f(lin['E'], GPa, 3)} GPa / {_f(lin['nu'], 1, 2)}; the two "
                f"differ by {_f(abs(lin['E'] / pb['E'] - 1) * 100, 1, 2)} % in E and hardly in "
                "nu, far less than the gap to Table 1, which comes from the packing "
                f"({_f(coord, 1, 3)} bonds per particle, grain boundaries "
                f"{_f(gbf, 1, 2)} of all bonds) rather than from this choice. "
                "The published values therefore cannot settle the reading; we "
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
        ratio = st / sb if st and sb else None
        text = (
            "**(c) Which tensile strength 9.3 MPa is.** Martin's 9.3 +- 1.3 MPa is a Brazilian "
            "(indirect) strength (physics-notes); the paper compared its *direct* tension "
            "test with it (Table 1, Sect. 3.2). To reproduce Table 1 we do the same: the "
            "calibration targets the direct-tension strength. Physically, direct tension of "
            f"crystalline rock is about {DIRECT_OVER_BRAZILIAN} x Brazilian, i.e. about "
            f"{DIRECT_OVER_BRAZILIAN * TARGETS['tension'][0] / MPa:.1f} MPa for this granite. "
            f"Our calibrated set gives direct {_f(st, MPa, 3)} MPa and Brazilian "
            f"{_f(sb, MPa, 3)} MPa: direct/Brazilian {_f(ratio, 1, 2)}"
        )
        if ratio is not None:
            near = abs(ratio / DIRECT_OVER_BRAZILIAN - 1) <= 0.15
            text += (
                f", {'within' if near else 'outside'} 15 % of the rock's {DIRECT_OVER_BRAZILIAN}. "
            )
            sb_band = _band(sb, "tension")
            text += (
                "Read as the Brazilian strength Martin measured, our Brazilian value is "
                + ("inside" if sb_band == "yes" else "outside")
                + " the 9.3 +- 1.3 MPa band."
            )
        else:
            text += "."
        self.add(text, "")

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
        self.add("## 8. KGD hydraulic fracture", "")
        variants = self.kgd_variants()
        if not variants:
            self.add("*(not run: see failed stages)*", "")
            return
        from fracnet.analysis.kgd import plane_strain_modulus

        k = variants[0][1]
        ks = _g(self.r, "specimens", "kgd") or {}
        Ep = plane_strain_modulus(k["E"], k["nu"])
        runs = ", ".join(f"`{key}`: {self.kgd_label(v)}" for key, v in variants)
        self.add(
            f"Specimen {_f(ks.get('width'), 0.01, 3)} x {_f(ks.get('height'), 0.01, 3)} cm with "
            f"one horizontal {_f(k.get('flaw_length'), 0.01, 2)} cm flaw at the centre, the full "
            "domain (both wings; no half symmetry). Injection at the constant **total** rate "
            f"Q0 = {_f(k['Q0'], 1, 3)} m^2/s per metre into the flaw pores (the paper's q'), "
            "`fix pore/network` with `scheme limited 0.5`, Table 2's hydraulic parameters; "
            f"{_f(k.get('confinement'), MPa, 3)} MPa servo confinement on all sides; densities "
            f"x {_f(k['density_scale'], 1, 3)} with dt = {_f(k['dt'], 1, 2)} s (mass scaling, "
            "docs/lab.md). The closed forms use the calibrated specimen's measured "
            f"E = {_f(k['E'], GPa, 3)} GPa, nu = {_f(k['nu'], 1, 3)} (E' = {_f(Ep, GPa, 3)} GPa), "
            f"mu = {_f(k['mu'], 1, 2)} Pa s, K_IC = {_f(k['K_IC'], MPa, 3)} MPa m^0.5: "
            f"dimensionless toughness K = {_f(k['dimensionless_toughness'], 1, 3)}, between the "
            "vertices, so the KGD half-length lies between the K-vertex (K large) and the "
            "M-vertex (K = 0) curves, both proportional to t^(2/3). The half-length is the crack "
            f"trajectory from each flaw tip (cracks linked within {_f(k.get('link_radii'), 1, 2)} "
            "mean radii), averaged over the two tips, plus the flaw half-length: measured from "
            f"the injection point. Runs: {runs}.",
            "",
            "The two runs differ only in Eq. 12. As published it updates a pore's pressure from "
            "the net channel inflow alone, so a pore whose area grows keeps its pressure: an "
            "opening crack costs no fluid. `volume_change yes` subtracts the pore-area change, "
            "dP = Kf (sum q dt - dVd) / Vd (physics-notes), so the opening fracture has to be "
            "filled with injected fluid, as in the KGD model; the fluid then acts as a stiff "
            "spring on the particles and the coupling needs a fluid update every mechanical step "
            "(docs/physics-fluid.md).",
            "",
        )

        def edge(v):
            return f"{_f(v['t_end'], 1, 3)} s" + (
                " (fracture reached the edge zone)" if v.get("stopped_at_edge") else ""
            )

        def fit(v):
            return f"{_f(v['exponent'], 1, 3)} (t >= {_f(v['fit_from'], 1, 3)} s)"

        rows_spec = [
            ("first crack (breakdown) after", lambda v: _f(v["breakdown_time"], 1, 3, "s")),
            ("max pore pressure before it", lambda v: _f(v["breakdown_pressure"], MPa, 3, "MPa")),
            (
                "LEFM estimate sigma_conf + K_IC / (pi a)^(1/2), a = flaw half-length",
                lambda v: _f(lefm_breakdown(v), MPa, 3, "MPa"),
            ),
            (
                "apparent toughness (p_break - sigma_conf) (pi a)^(1/2)",
                lambda v: (
                    _f(apparent_toughness(v), MPa, 3, "MPa m^0.5")
                    + f" (K_IC of the closed forms: {_f(v.get('K_IC'), MPa, 3)})"
                ),
            ),
            ("max pore pressure overall", lambda v: _f(v["peak_pressure"], MPa, 3, "MPa")),
            ("end of the run", edge),
            ("cracks", lambda v: str(v["cracks"])),
            ("half-length at the end", lambda v: _f(v["l_end"], 1, 3, "m")),
            ("fitted exponent n of l = A t^n (KGD: 2/3)", fit),
            ("l / l(M-vertex) at the end", lambda v: _f(v["ratio_m"], 1, 3)),
            ("l / l(K-vertex) at the end", lambda v: _f(v["ratio_k"], 1, 3)),
            ("l / l(paper Eq. 26, C = 0.539, E')", lambda v: _f(v["ratio_c539"], 1, 3)),
            ("l / l(paper Eq. 26, C = 0.515, E')", lambda v: _f(v["ratio_c515"], 1, 3)),
            ("injected volume Q0 t", lambda v: _f(v.get("injected_volume"), 1, 3, "m^2")),
            (
                "increase of the summed pore areas (opening volume)",
                lambda v: _f(v.get("opening_volume"), 1, 3, "m^2"),
            ),
            ("opening volume / injected volume", lambda v: _f(v.get("opening_fraction"), 1, 3)),
            ("wall time", lambda v: _f(v.get("wall_time"), 1, 3, "s")),
        ]
        self.table(
            ["quantity", *(self.kgd_label(v) for _, v in variants)],
            [[label, *(fn(v) for _, v in variants)] for label, fn in rows_spec],
        )
        self.figure(
            figs.get("kgd"),
            "Fracture half-length against time with the M-vertex, the "
            "K-vertex and the paper's Eq. 26 (C = 0.539, 0.515) as published",
        )
        self.figure(
            figs.get("kgd_pressure"), "Maximum pore pressure and crack count during the injection"
        )
        for key, v in variants:
            self.figure(
                figs.get(f"{key}_cracks"), f"KGD cracks at the end of the run, {self.kgd_label(v)}"
            )
        self.add(*self.kgd_discussion(variants), "")
        for key, pr in (_g(self.r, "kgd_probe") or {}).items():
            self.add(self.kgd_probe_text(key, pr, variants), "")
        ms = {key: v for key, v in (_g(self.r, "kgd") or {}).items() if key.startswith("kgd_small")}
        if ms:
            self.add(
                "Mass-scaling check on the small KGD specimen (10 x 10 cm, Eq. 12 as published): "
                "real densities with dt = 1e-7 s against densities x 100 with dt = 1e-6 s.",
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

    @staticmethod
    def kgd_probe_text(key: str, pr: dict, variants: list[tuple[str, dict]]) -> str:
        """The run with the pore-volume term and Table 2's m (expected to blow up)."""
        m, kf = pr.get("expansion"), pr.get("bulk_modulus")
        jump = -kf * (m - 1) if m is not None and kf is not None else None
        ref = next((v for _, v in variants if v.get("volume_change") == "yes"), None)
        first = pr.get("first_crack")
        text = (
            f"Why m = {_f((ref or {}).get('expansion'), 1, 3)} in the run with the pore-volume "
            f"term: Eq. 13 multiplies the area of every pore next to a broken channel by m, so "
            f"with Table 2's m = {_f(m, 1, 3)} a new crack makes Vd jump by a factor m in one "
            f"update and the term drops the pressure of those pores by Kf (m - 1) = "
            f"{_f(None if jump is None else -jump, MPa, 4)} MPa of suction. The same run with "
            f"m = {_f(m, 1, 3)} (`{key}`, specimen `{pr.get('specimen')}`, injection cut at "
            f"{_f(pr.get('tinject'), 1, 3)} s) "
        )
        if pr.get("error"):
            text += (
                f"stopped at t = {_f(pr.get('t_reached'), 1, 3)} s (last history row) with "
                f"`{pr['error']}`; "
            )
        else:
            text += f"ran to t = {_f(pr.get('t_reached'), 1, 3)} s without an error; "
        if first is not None:
            text += f"its first crack appeared at {_f(first, 1, 3)} s"
        else:
            text += "its history shows no crack up to that last row"
        text += f" ({pr.get('cracks')} cracks in the last row)"
        if ref and ref.get("breakdown_time") is not None:
            text += (
                f"; the run with m = {_f(ref.get('expansion'), 1, 3)} had its first crack at "
                f"{_f(ref['breakdown_time'], 1, 3)} s"
            )
        return text + "."

    @staticmethod
    def kgd_discussion(variants: list[tuple[str, dict]]) -> list[str]:
        """Generated reading of the KGD runs: every statement follows from the numbers."""
        out = []

        def num(x) -> float | None:
            return float(x) if x is not None and math.isfinite(float(x)) else None

        for _, v in variants:
            name = "As published" if v.get("volume_change") == "no" else "With the pore-volume term"
            n, rm, rk = num(v.get("exponent")), num(v.get("ratio_m")), num(v.get("ratio_k"))
            fr = num(v.get("opening_fraction"))
            parts = []
            if n is not None:
                close = abs(n - 2 / 3) <= KGD_EXPONENT_TOLERANCE
                parts.append(
                    f"the fitted exponent is {n:.2f}, "
                    + ("close to" if close else "not")
                    + f" the KGD 2/3 (within {KGD_EXPONENT_TOLERANCE})"
                )
            else:
                parts.append("no exponent could be fitted (fewer than three growing samples)")
            if rm is not None and rk is not None:
                if rk >= 1 and rm <= 1:
                    where = "between the K- and M-vertex curves, where the KGD solution lies"
                elif rm > 1:
                    where = f"{rm:.2g} times the M-vertex length, above both vertex curves"
                else:
                    where = f"{rk:.2g} times the K-vertex length, below both vertex curves"
                parts.append(f"the final half-length is {where}")
            if fr is not None:
                if fr > 1:
                    parts.append(
                        f"the pores opened by {fr:.3g} times the injected volume, so fluid "
                        "volume was created as they opened"
                    )
                else:
                    parts.append(
                        f"the pore-area increase is {fr:.3g} of the injected volume (the rest is "
                        "stored by compressing the fluid, in the fracture and in the intact "
                        "pores it leaks into)"
                    )
            out.append(f"{name}: " + "; ".join(parts) + ".")
        if len(variants) == 2:
            a, b = variants[0][1], variants[1][1]
            na, nb = num(a.get("exponent")), num(b.get("exponent"))
            if na is not None and nb is not None:
                closer = "closer to" if abs(nb - 2 / 3) < abs(na - 2 / 3) else "not closer to"
                out.append(
                    f"Adding the pore-volume term changes the exponent from {na:.2f} to {nb:.2f}, "
                    f"{closer} 2/3."
                )
            pa, pb = num(a.get("breakdown_pressure")), num(b.get("breakdown_pressure"))
            pl = lefm_breakdown(a)
            if pa is not None and pb is not None:
                out.append(
                    f"Breakdown pressure {pa / MPa:.3g} MPa as published, {pb / MPa:.3g} MPa with "
                    "the term"
                    + (
                        f", against {pl / MPa:.3g} MPa for a straight crack of the flaw's length "
                        "in linear elastic fracture mechanics (confinement + K_IC / (pi a)^(1/2))."
                        if pl is not None
                        else "."
                    )
                )
            la, lb = num(a.get("ratio_m")), num(b.get("ratio_m"))
            if la is not None and lb is not None:
                out.append(
                    f"At the end, l / l_M is {la:.3g} as published and {lb:.3g} with the term."
                )
        out.append(
            "Not isolated by these runs, and so not claimed as causes: the half-length counts "
            "broken bonds, which can run ahead of the fluid; the crack apertures come from the "
            "crack-aperture law of Table 2 (a_c0, m), which the paper determined against this "
            "benchmark (Sect. 3.2) and which we kept unchanged; the full domain has a flaw at "
            "the centre instead of the paper's half model; densities are scaled."
        )
        return [" ".join(out)]

    def timings(self) -> None:
        self.add("## 9. Timings and commands", "")
        st = self.r.get("stages", {})
        self.table(
            ["stage", "status", "wall time"],
            [[k, v["status"], _f(v["wall_time"], 1, 3, "s")] for k, v in st.items()],
        )
        runs = self.r.get("runs", {})
        self.table(
            [
                "run",
                "test",
                "ranks",
                "steps",
                "wall time",
                "us per particle-step",
                "lost-atom / lost-bond warnings",
            ],
            [
                [
                    key,
                    v["test"],
                    str(v["nprocs"]),
                    str(v.get("steps")),
                    _f(v["wall_time"], 1, 3, "s"),
                    self._cost(key, v),
                    f"{v.get('lost_atom_warnings', 'n/a')} / {v.get('lost_bond_warnings', 'n/a')}",
                ]
                for key, v in runs.items()
            ],
        )
        self.add(
            "us per particle-step = wall time x ranks / (steps x particles). Lost-atom and "
            "lost-bond warnings: post-peak, disks ejected through the free sides and broken "
            "joints stretched beyond the ghost cutoff are dropped with a warning (the decks' "
            "`thermo_modify lost warn lost/bond warn`).",
            "",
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
        if v.get("specimen"):
            spec = v["specimen"]
        elif test == "brazilian":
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
