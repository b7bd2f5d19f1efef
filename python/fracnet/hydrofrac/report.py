"""docs/hydraulics.md and its figures from the results of a campaign (hydraulics.json).

Every number of the report comes from the campaign's results; nothing is typed by hand.
The words around the numbers are the template ``hydraulics.md.tmpl`` in
``python/fracnet/templates/`` (:mod:`fracnet.templates`); :func:`write_report` computes the
formatted values and table rows of each section and renders its blocks.
"""

from __future__ import annotations

import json
import math
import platform
from pathlib import Path

import numpy as np

from fracnet.repo import REPO_ROOT as REPO
from fracnet.repo import git_commit
from fracnet.templates import render

IMG = "img/hydraulics"
#: The template of the report (hydraulics.md.tmpl in python/fracnet/templates/).
TEMPLATE = "hydraulics"
#: Targets of the hydraulics issue.
TARGETS = {
    "sneddon": 0.10,
    "toughness_spread": 0.10,
    "breakdown_time": 0.15,
    "length": 0.15,
    "pressure": 0.20,
    "opening": 0.20,
    "exponent": 0.10,
    "viscous": 0.15,
    "balance": 1e-9,
}


def _f(x, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return f"{x:.{digits}g}"


def _yes(ok: bool | None) -> str:
    if ok is None:
        return "n/a"
    return "yes" if ok else "**no**"


def _run_commits(results: dict) -> str:
    """Each distinct source commit of the runs with the number of runs made with it."""
    from collections import Counter

    counts = Counter(results.get("runs", {}).values())
    return ", ".join(f"`{c}` ({n})" for c, n in sorted(counts.items())) or "none recorded"


def _commit() -> str:
    return str(git_commit())


def _save(fig, img: Path, name: str, out: dict[str, str]) -> None:
    """Write figure ``name``.png into ``img`` and record it in ``out``."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(img / f"{name}.png", dpi=110)
    plt.close(fig)
    out[name] = f"{name}.png"


def figures(results: dict, img: Path) -> dict[str, str]:
    """Write the figures; return {key: file name}."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fracnet.analysis import kgd as kgd_laws
    from fracnet.analysis import kgd_reference as ref

    img.mkdir(parents=True, exist_ok=True)
    out: dict[str, str] = {}
    E_prime = results["intact"]["E_prime"]
    summary = results.get("summary", {})

    if "sneddon" in results:
        s = results["sneddon"]
        fig, ax = plt.subplots(1, 2, figsize=(10, 4))
        p = np.linspace(0, s["p_range"][1], 10)
        ax[0].plot(p / 1e6, s["compliance"] * p * 1e9, "ko-", ms=3, label="fracnet (fit)")
        ax[0].plot(
            p / 1e6, s["compliance_sneddon"] * p * 1e9, "b--", label="Sneddon 2 pi l0^2 / E'"
        )
        ax[0].set_xlabel("net pressure (MPa)")
        ax[0].set_ylabel("opening volume (mm^2 per m)")
        ax[0].legend(fontsize="small")
        ps = np.asarray(s["profile_s"]) * 1e3
        pw = np.asarray(s["profile_w"], dtype=float)
        pe = np.asarray(s["profile_ellipse"], dtype=float)
        ax[1].plot(ps, pw * 1e6, "ko", label="fracnet (pore centres 0.5-3 D beside the slit)")
        ax[1].plot(ps, pe * 1e6, "b--", label="Sneddon, the faces: 4 p (l0^2 - s^2)^(1/2) / E'")
        k = s["profile_misfit"]["amplitude_over_sneddon"]
        if k is not None and math.isfinite(k):  # the ellipse fitted to the points: the shape
            ax[1].plot(ps, np.asarray(s["profile_fitted"]) * 1e6, "b:", label=f"ellipse x {k:.2f}")
        ax[1].set_xlabel("position along the slit (mm)")
        ax[1].set_ylabel("opening (um)")
        ax[1].legend(fontsize="small")
        _save(fig, img, "sneddon", out)

    if "resistance" in summary:
        kr = summary["resistance"]
        fig, ax = plt.subplots(figsize=(6, 4))
        colours: dict[str, str] = {}
        for key, run in results["toughness"].items():
            l0 = key.split("/")[0]
            t = np.asarray(run["times"])
            grown = t > (run["breakdown_time"] or np.inf)
            first = l0 not in colours
            colours.setdefault(l0, f"C{len(colours)}")
            ax.plot(
                np.asarray(run["extension"])[grown] * 1e3,
                np.asarray(run["K_apparent"])[grown] / 1e6,
                "o",
                ms=3,
                color=colours[l0],
                label=f"l0 = {l0} mm" if first else None,
            )
            ax.plot([0], [run["breakdown_toughness"] / 1e6], "*", color=colours[l0], ms=9)
        if "K0" in kr:
            x = np.linspace(0, max(kr["extension"], default=0.01), 10)
            ax.plot(x * 1e3, (kr["K0"] + kr["slope"] * x) / 1e6, "k--", label="linear fit")
        ax.set_xlabel("crack extension l - l0 (mm)")
        ax.set_ylabel("K = p_net (pi l)^1/2 (MPa m^0.5)")
        ax.legend(fontsize="small")
        _save(fig, img, "toughness", out)

    for group, name in (("kgd", "kgd"), ("viscous", "viscous")):
        runs = results.get(group)
        if not runs:
            continue
        tag = "seed " if group == "kgd" else "sigma0 "
        comp = summary.get(group, {})
        fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
        t_all = [t for r in runs.values() for t in r["times"] if t > 0]
        if not t_all:
            plt.close(fig)
            continue
        tt = np.geomspace(min(t_all), max(t_all), 60)
        first = next(iter(runs.values()))
        for key, run in runs.items():
            t = np.asarray(run["times"])
            w = np.asarray(run["wing_lengths"])
            pos = t > 0
            for side, mk in zip(w, ("o", "s"), strict=True):
                ax[0].loglog(t[pos], side[pos], mk, ms=3, mfc="none", label=f"{tag}{key}")
            ax[1].plot(t[pos], np.asarray(run["p_net"])[pos] / 1e6, "o", ms=3, label=f"{tag}{key}")
            ax[2].plot(t[pos], np.asarray(run["w0"])[pos] * 1e6, "o", ms=3, label=f"{tag}{key}")
        c0 = comp.get(next(iter(comp), ""), {})
        if "K_IC" in c0:
            sol = ref.kgd_solution(tt, E_prime, first["mu"], c0["K_IC"], first["Q"], c0["C_L"])
            label = f"transition (K_IC {c0['K_IC'] / 1e6:.2f}, C_L {c0['C_L']:.2g})"
            ax[0].loglog(tt, sol.half_length, "k-", label=label)
            ax[1].plot(tt, sol.p_net / 1e6, "k-", label=label)
            ax[2].plot(tt, sol.w0 * 1e6, "k-", label=label)
            m = ref.m_vertex(tt, E_prime, first["mu"], first["Q"])
            ax[0].loglog(tt, m[0], "b--", label="M-vertex")
            k = ref.k_vertex(tt, E_prime, c0["K_IC"], first["Q"])
            ax[0].loglog(tt, k[0], "g-.", label="K-vertex")
        if group == "kgd":
            for C, style in ((kgd_laws.C_GEERTSMA_DE_KLERK, ":"), (kgd_laws.C_SPENCE_SHARP, ":")):
                ax[0].loglog(
                    tt,
                    kgd_laws.paper_half_length(tt, first["Q"], E_prime, first["mu"], C),
                    "r" + style,
                    lw=1,
                    label=f"paper Eq. 26, C = {C}",
                )
        l0, W = first["half_length0"], first["width"]
        ax[0].axhspan(2 * l0, W / 4, color="0.9", zorder=0)
        ax[0].set_xlabel("time (s)")
        ax[0].set_ylabel("half-length of each wing (m)")
        ax[1].set_xlabel("time (s)")
        ax[1].set_ylabel("net pressure at the well (MPa)")
        ax[2].set_xlabel("time (s)")
        ax[2].set_ylabel("opening at the well (um)")
        for a in ax:
            a.legend(fontsize="x-small")
        _save(fig, img, name, out)

    if "coupling" in results:
        fig, ax = plt.subplots(figsize=(7, 4))
        for key, v in results["coupling"].items():
            if v.get("stable"):
                ax.plot(v["time"], np.asarray(v["pressure"]) / 1e6, lw=1, label=key)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("largest pore pressure (MPa)")
        ax.legend(fontsize="x-small")
        _save(fig, img, "coupling", out)
    return out


def _shape_row(m: dict | None) -> str:
    """The opening-shape row of the Sneddon table."""
    if not m or not m.get("points"):
        return _text("sneddon_shape_na")
    return _text(
        "sneddon_shape",
        ellipse=_f(m.get("ellipse")),
        triangle=_f(m.get("triangle")),
        uniform=_f(m.get("uniform")),
        points=str(m["points"]),
        elliptical=_yes(m.get("elliptical")),
    )


def _ranks(results: dict) -> str:
    """'N runs on R ranks' for each rank count of the runs."""
    ranks = results.get("run_ranks", {})
    counts = {r: sum(1 for v in ranks.values() if v == r) for r in sorted(set(ranks.values()))}
    return (
        ", ".join(
            f"{n} on an unknown number of ranks" if r == 0 else f"{n} on {r} rank{'s' * (r > 1)}"
            for r, n in counts.items()
        )
        or "?"
    )


def _text(block: str, **values: str) -> str:
    """Block ``block`` of the report's template, filled with ``values``."""
    return render(TEMPLATE, block, values)


def _lines(block: str, **values: str) -> list[str]:
    """The lines of block ``block`` filled with ``values``."""
    return _text(block, **values).split("\n")


def _rows(rows: list[str]) -> str:
    """Table rows (the header and the rule are the template's)."""
    return "\n".join(rows)


def _figure(figs: dict[str, str], key: str, name: str) -> list[str]:
    """The figure ``key`` (alt text ``name``) and a blank line, if it was drawn."""
    if key not in figs:
        return []
    return [*_lines("figure", name=name, path=f"{IMG}/{figs[key]}"), ""]


def write_report(results: dict, docs: Path) -> Path:
    """docs/hydraulics.md (and docs/img/hydraulics/)."""
    from fracnet.analysis import kgd as kgd_laws

    commit = _commit()  # before the figures are rewritten (they are tracked files)
    figs = figures(results, docs / IMG)
    plan = results["plan"]
    summ = results.get("summary", {})
    E_prime = results["intact"]["E_prime"]
    walls = results.get("run_wall_times", {})
    L: list[str] = _lines(
        "header",
        commit=commit,
        run_commits=_run_commits(results),
        plan=str(plan["name"]),
        preset=str(plan["kgd_preset"]),
        machine=platform.node(),
        python=platform.python_version(),
        wall_time=_f(results.get("wall_time", math.nan) / 60, 3),
        run_wall_time=_f(sum(walls.values()) / 60, 3),
        runs=str(len(walls)),
        ranks=_ranks(results),
        dt=f"{plan['dt']:g}",
        density_scale=f"{plan['density_scale']:g}",
        every=str(plan["every"]),
        a_res=f"{plan['a_res']:g}",
        E_prime=_f(E_prime / 1e9),
        E=_f(results["intact"]["E"] / 1e9),
        nu=_f(results["intact"]["nu"]),
    )
    L.append("")
    if "steps_check" in results:
        rows = [
            f"| {key} | {v['dt']:g} | {v['density_scale']:g} | {_f(v['breakdown_time'])} | "
            f"{_f(v['breakdown_pressure'] / 1e6)} | {v['cracks']} | "
            f"{' / '.join(_f(w * 100) for w in v['wings_end'])} | "
            f"{_f(v['p_net_end'] / 1e6)} |"
            for key, v in results["steps_check"].items()
        ]
        L += _lines(
            "steps_check",
            seed=str(plan["seeds"][0]),
            tinject=f"{plan['check_tinject']:g}",
            rows=_rows(rows),
        )
        L.append("")
    if "coupling" in results:
        rows = []
        stable_n = []
        for key, v in results["coupling"].items():
            if v.get("stable") and v["predictor"]:
                stable_n.append(v["every"])
            rows.append(
                f"| {key} | {v['every']} | {'yes' if v['predictor'] else 'no'} | "
                f"{_yes(v.get('completed'))} | {_yes(v.get('stable'))} | "
                f"{_f(v.get('max_pressure', math.nan) / 1e6)} | "
                f"{v.get('cracks', 'n/a')} | {_f(v.get('pressure_rms_vs_every_1'))} | "
                f"{_f(v.get('wall_time'))} |"
            )
        L += _lines(
            "coupling",
            seed=str(plan["seeds"][0]),
            tinject=f"{plan['every_n_tinject']:g}",
            rows=_rows(rows),
            largest=str(max(stable_n)) if stable_n else "none",
        )
        L.append("")
        L += _figure(figs, "coupling", "coupling")
    if "sneddon" in results:
        s = results["sneddon"]
        L += _lines(
            "sneddon",
            half_length=_f(s["half_length"] * 100),
            compliance=_f(s["compliance"]),
            correlation=_f(s["correlation"], 4),
            compliance_sneddon=_f(s["compliance_sneddon"]),
            target=f"{TARGETS['sneddon']:.0%}",
            ratio=_f(s["ratio"]),
            ratio_ok=_yes(abs(s["ratio"] - 1) <= TARGETS["sneddon"]),
            effective_half_length=_f(s.get("effective_half_length", math.nan) * 100),
            ratio_effective=_f(s.get("ratio_effective")),
            ratio_effective_ok=_yes(
                abs(s.get("ratio_effective", math.nan) - 1) <= TARGETS["sneddon"]
            ),
            shape=_shape_row(s.get("profile_misfit")),
            E_prime_compliance=_f(s["E_prime_from_compliance"] / 1e9),
            E_prime=_f(E_prime / 1e9),
        )
        L.append("")
        L += _figure(figs, "sneddon", "Sneddon")
    if "toughness" in results:
        kr = summ.get("resistance", {})
        rows = []
        for key, run in results["toughness"].items():
            l0, seed = key.split("/") if "/" in key else (key, "s0")
            rows.append(
                f"| {l0} | {seed} | {_f(run['breakdown_time'])} | "
                f"{_f(run['breakdown_pressure'] / 1e6)} | {_f(run['breakdown_toughness'] / 1e6)} |"
            )
        slits = [
            f"| {l0} | {len(v['values'])} | {_f(v['mean'] / 1e6)} | {_f(v['std'] / 1e6)} | "
            f"{_f(v['std'] / v['mean'])} |"
            for l0, v in summ.get("breakdown_toughness_by_slit", {}).items()
        ]
        dev = summ.get("breakdown_toughness_deviation")
        dev_ok = dev is not None and math.isfinite(dev) and dev <= TARGETS["toughness_spread"]
        L += _lines(
            "toughness",
            rate=f"{plan['toughness_Q']:g}",
            rows=_rows(rows),
            slits=_rows(slits),
            deviation=_f(dev),
            target=f"{TARGETS['toughness_spread']:.0%}",
            deviation_ok=_yes(dev_ok),
        )
        if "K0" in kr:
            L += _lines("toughness_resistance", K0=_f(kr["K0"] / 1e6), slope=_f(kr["slope"] / 1e6))
        L.append("")
        L += _figure(figs, "toughness", "toughness")
    if summ.get("breakdown_times"):
        tol = TARGETS["breakdown_time"]
        rows = []
        for key, v in summ["breakdown_times"].items():
            m, pr, pl = v["measured"], v["predicted"], v.get("predicted_with_leakoff")
            ratio = m / pr if m and pr else math.nan
            ok = abs(ratio - 1) <= tol if math.isfinite(ratio) else None
            if m and pl and all(pl):
                r_hi, r_lo = m / pl[0], m / pl[1]  # more leak-off: later, a lower ratio
                ok_l = r_lo <= 1 + tol and r_hi >= 1 - tol
                with_l = f"{_f(pl[0])}-{_f(pl[1])} | {_f(r_lo)}-{_f(r_hi)} | {_yes(ok_l)}"
            else:
                with_l = "n/a | | "
            rows.append(f"| {key} | {_f(m)} | {_f(pr)} | {_f(ratio)} | {_yes(ok)} | {with_l} |")
        L += _lines("breakdown", rows=_rows(rows))
        L.append("")
    for group in ("kgd", "viscous"):
        comp = summ.get(group)
        if not comp:
            continue
        runs = results[group]
        first = next(iter(runs.values()))
        lr, pr_, wr, ex, lm, em = [], [], [], [], [], []
        rows = []
        for key, c in comp.items():
            if "l_ratio_wings" not in c:
                rows.append(f"| {key} | {c.get('window_frames', 0)} | n/a | | | | | | | | |")
                continue
            lr += c["l_ratio_wings"]
            ex += c["exponents"]
            lm.append(c["l_ratio_mean"])
            em.append(c["exponent_mean"])
            pr_.append(c["p_ratio"])
            wr.append(c["w0_ratio"])
            rows.append(
                f"| {key} | {c['window_frames']} | {_f(c['K'])} | {_f(c['K_IC'] / 1e6)} | "
                f"{_f(c['C_L'])} | {' / '.join(_f(v) for v in c['l_ratio_wings'])} | "
                f"{_f(c['l_ratio_mean'])} | {' / '.join(_f(v) for v in c['exponents'])} | "
                f"{_f(c['exponent_mean'])} | {_f(c['p_ratio'])} | {_f(c['w0_ratio'])} |"
            )
        lag_rows = [
            f"| {key} | {_f(run['confine'] / 1e6)} | {_f(run['lag_parameter'])} | "
            f"{' / '.join(_f(v) for v in run['front_over_tip'])} |"
            for key, run in runs.items()
            if "lag_parameter" in run
        ]
        L += _lines(
            "group",
            title=_text(f"title_{group}"),
            Q=f"{first['Q']:g}",
            mu=f"{first['mu']:g}",
            half_length=_f(first["half_length0"] * 100),
            rows=_rows(rows),
            lag_rows=_rows(lag_rows),
        )
        if lr and group == "viscous":
            tol = TARGETS["viscous"]
            L.append("")
            for key, c in comp.items():
                if "l_ratio_wings" not in c:
                    continue
                L += _lines(
                    "viscous_run",
                    run=key,
                    l_ratio=_f(c["l_ratio_mean"]),
                    target=f"{tol:.0%}",
                    l_ok=_yes(abs(c["l_ratio_mean"] - 1) <= tol),
                    p_ratio=_f(c["p_ratio"]),
                    p_ok=_yes(abs(c["p_ratio"] - 1) <= tol),
                    w0_ratio=_f(c["w0_ratio"]),
                    w0_ok=_yes(abs(c["w0_ratio"] - 1) <= tol),
                    exponent=_f(c["exponent_mean"]),
                    exponent_ok=_yes(abs(c["exponent_mean"] - 2 / 3) <= TARGETS["exponent"]),
                )
        elif lr:
            tol_l = TARGETS["length"]

            def ms(v):
                return f"{np.mean(v):.3g} +- {np.std(v):.2g}"

            L.append("")
            L += _lines(
                "kgd_ensemble",
                l_wings=ms(lr),
                target=f"{tol_l:.0%}",
                l_ok=_yes(abs(np.mean(lr) - 1) <= tol_l),
                l_mean=ms(lm),
                exponent_wings=ms(ex),
                exponent_mean=ms(em),
                exponent_ok=_yes(abs(np.mean(em) - 2 / 3) <= TARGETS["exponent"]),
                p_ratio=ms(pr_),
                p_ok=_yes(abs(np.mean(pr_) - 1) <= TARGETS["pressure"]),
                w0_ratio=ms(wr),
                w0_ok=_yes(abs(np.mean(wr) - 1) <= TARGETS["opening"]),
            )
            fw = [c["framewise"] for c in comp.values() if "framewise" in c]
            if fw:
                L.append("")
                L += _lines(
                    "kgd_framewise",
                    K_min=f"{min(f['K_range'][0] for f in fw) / 1e6:.3g}",
                    K_max=f"{max(f['K_range'][1] for f in fw) / 1e6:.3g}",
                    l_ratio=ms([f["l_ratio_mean"] for f in fw]),
                    p_ratio=ms([f["p_ratio"] for f in fw]),
                    w0_ratio=ms([f["w0_ratio"] for f in fw]),
                )
        L.append("")
        L += _figure(figs, group, group)
    # mass
    balances: list[tuple[str, dict]] = []
    if "sneddon" in results:
        balances.append(("sneddon", results["sneddon"]["balance"]))
    vis = results.get("viscous", {})
    if "balance" in vis:  # one run (results before 0.3)
        balances.append(("viscous", vis["balance"]))
    else:
        balances += [(f"viscous {k}", r["balance"]) for k, r in vis.items()]
    for group in ("toughness", "kgd"):
        for key, run in results.get(group, {}).items():
            balances.append((f"{group} {key}", run["balance"]))
    if balances:
        worst = max(b["max_relative_error"] for _, b in balances)
        L += _lines(
            "mass",
            rows=_rows(
                [
                    f"| {key} | {_f(b['max_relative_error'])} | "
                    f"{_f(b['opening_over_injected_plus_unfilled'], 4)} | "
                    f"{_f(b['final_injected'])} | {_f(b['final_unfilled'])} |"
                    for key, b in balances
                ]
            ),
            worst=_f(worst),
            target=f"{TARGETS['balance']:g}",
            worst_ok=_yes(worst <= TARGETS["balance"]),
        )
        L.append("")
    # the paper's Eq. 26
    q, mu = plan["Q"], plan["mu"]
    L += _lines(
        "paper_and_method",
        total_rate_C=f"{kgd_laws.M_VERTEX_PREFACTOR / 12 ** (1 / 6):.3f}",
        E_prime=_f(E_prime / 1e9),
        eq26=_f(float(kgd_laws.paper_half_length(1.0, q, E_prime, mu, 0.539)) * 100),
        material_sha256=results.get("material_sha256", "not recorded")[:12],
    )
    L.append("")
    path = docs / "hydraulics.md"
    path.write_text("\n".join(L) + "\n")
    return path


def main(results_path: str | Path, docs: str | Path = REPO / "docs") -> Path:
    results = json.loads(Path(results_path).read_text())
    return write_report(results, Path(docs))
