"""Set up one run of the two-flaw cases (paper Sect. 4.1): specimen files and deck variables.

``fracnet case setup A -o out/cases/case_A`` writes into the run directory

* the generator's files for case A (``inputs/specimens/case_A.toml``) with bond style
  ``gbm/2d``: ``specimen.data``, ``network.txt``, ``joints.txt``, ``coefficients.in``,
  ``specimen.json`` (and ``minerals.png``);
* ``case.in``: the LAMMPS variables the deck ``inputs/case_common.in`` needs from Python --
  the fluid keywords of the material file, the atoms on the flaw faces, the ghost cutoff
  that covers every pore ring, the wall stiffness;
* ``case.json``: what was asked (case, specimen, material, size, flaw scale), so that a
  second call with the same request leaves the files alone (the deck calls it every time).

Physics (the defaults, docs/cases.md): the calibrated material
(``inputs/materials/lac_du_bonnet_calibrated.toml``), the mass-conserving fluid model
(``model mass``: implicit pressure, the predictor between updates) with the residual crack
aperture of the hydraulic-fracture validation (docs/hydraulics.md), and mass scaling by
``density_scale`` (every density multiplied, the stable step by its square root).
``fluid="paper"`` gives Eq. 12 as published with the limited scheme and Table 2's crack law.
``case.in`` carries the stable step of the written (scaled) specimen, dt_s = sqrt(m_min /
k_max) (:mod:`fracnet.specimen.timestep`); the deck runs at a fraction of it.

Variants: ``--specimen 1`` / ``2`` is the same case on specimen 1 / 2 (Fig. 24-25, seed
1 / 2); ``--size S`` shrinks the specimen to S x S and ``--flaw-scale F`` scales the flaw
lengths and the centre spacing by F about the specimen centre (flaw width and particle
sizes unchanged) -- the small cases of ``make cases QUICK=1``, ``make demo`` and the tests.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from fracnet.decks import RESIDUAL_APERTURE, fluid_options
from fracnet.materials import CALIBRATED, Material, load_material, scaled_material
from fracnet.repo import INPUTS

PRESETS = INPUTS / "specimens"
CASES = ("A", "B", "C")
#: Fluid models of the case decks: ``mass`` (the default) and ``paper`` (Eq. 12 as published).
FLUID_MODELS = ("mass", "paper")
#: The material of the cases: the calibrated Lac du Bonnet granite (docs/lab.md).
CASE_MATERIAL = CALIBRATED
#: Mass scaling of the case decks (docs/cases.md "Mass scaling" for its check).
DENSITY_SCALE = 400.0
#: Format version of case.json / case.in.
SETUP_VERSION = 2


def run_name(case: str, specimen: int = 0, seed: int = 0) -> str:
    """The paper's label of a run: ``case_A`` for specimen 0, ``case_A1`` for specimen 1;
    perturbation ``seed`` > 0 adds ``_s<seed>`` (``case_A1_s2``)."""
    check_case(case)
    return f"case_{case}" + ("" if specimen == 0 else str(specimen)) + (f"_s{seed}" if seed else "")


def check_case(case: str) -> None:
    if case not in CASES:
        raise ValueError(f"case: must be one of {', '.join(CASES)}, got {case!r}")


def case_params(
    case: str,
    specimen: int = 0,
    material: str | Path | None = None,
    size: float | None = None,
    flaw_scale: float = 1.0,
    plots: bool = True,
):
    """Generator parameters of one run: the preset of the case, with bond style gbm/2d.

    Parameters
    ----------
    case : {"A", "B", "C"}
        Flaw configuration (aligned, perpendicular, parallel).
    specimen : int
        Specimen 0, 1 or 2 of Fig. 24 (the seed; any non-negative integer is accepted).
    material : path, optional
        Material file (default: the calibrated material, :data:`CASE_MATERIAL`).
    size : float, optional
        Side of the square specimen (m); default that of the preset (0.2 m).
    flaw_scale : float
        Factor on the flaw lengths and on the flaws' offsets from the specimen centre.
    plots : bool
        Write ``minerals.png``.
    """
    from fracnet.specimen.params import load_params

    check_case(case)
    if isinstance(specimen, bool) or not isinstance(specimen, int) or specimen < 0:
        raise ValueError(f"specimen: must be a non-negative integer, got {specimen!r}")
    if not (isinstance(flaw_scale, int | float) and 0 < flaw_scale <= 1):
        raise ValueError(f"flaw_scale: must be in (0, 1], got {flaw_scale!r}")
    p = load_params(PRESETS / f"case_{case}.toml")
    width = p.width if size is None else float(size)
    height = p.height if size is None else float(size)
    if not width > 0:
        raise ValueError(f"size: must be > 0 m, got {size!r}")
    centre0 = np.array([0.5 * p.width, 0.5 * p.height])
    centre1 = np.array([0.5 * width, 0.5 * height])
    flaws = tuple(
        replace(
            f,
            centre=tuple(float(v) for v in centre1 + flaw_scale * (np.asarray(f.centre) - centre0)),
            length=f.length * flaw_scale,
        )
        for f in p.flaws
    )
    return replace(
        p,
        name=run_name(case, specimen),
        seed=specimen,
        width=width,
        height=height,
        flaws=flaws,
        material_path=Path(material) if material is not None else CASE_MATERIAL,
        bond_model="gbm/2d",
        plots=plots,
    )


def ghost_cutoff(network, x: np.ndarray, skin: float) -> float:
    """Ghost cutoff (m) that puts, for every pore and channel, the atoms its owner needs
    (the ring, the neighbouring pores' anchors) within reach: ``fix pore/network``'s rule
    (docs/fix_pore_network.md, "Parallel notes"), with 20 % margin plus the neighbour skin."""
    ptr, ring = network.ring_ptr, network.ring_atoms - 1
    pore_of = np.repeat(np.arange(network.n_pores), np.diff(ptr))
    anchor = np.minimum.reduceat(ring, ptr[:-1])  # the lowest atom ID of a ring owns the pore
    reach = float(np.linalg.norm(x[ring] - x[anchor[pore_of]], axis=1).max())
    ch = network.channels
    inner = (ch[:, 2] > 0) & (ch[:, 3] > 0)
    left, right = anchor[ch[inner, 2] - 1], anchor[ch[inner, 3] - 1]
    own = ch[inner, 0] - 1  # a channel lives on its lower-ID atom
    for a, b in ((own, left), (own, right), (left, right)):
        reach = max(reach, float(np.linalg.norm(x[a] - x[b], axis=1).max(initial=0.0)))
    return 1.2 * float(reach) + skin


def _case_in(spec, material: Material, request: dict, dt_stable: float) -> str:
    p = spec.params
    flaw_atoms = np.unique(np.concatenate([c.ravel() for c in spec.flaw_cut])) + 1
    skin = 2.0e-4
    cutoff = max(ghost_cutoff(spec.network.network, spec.x, skin), 4.0 * float(spec.r.max()))
    if request["fluid"] == "mass":
        options = fluid_options(material, "mass", residual=(RESIDUAL_APERTURE, 1.0))
        # implicit pressure (the model's default), the predictor between updates
        scheme = ""
    else:
        options = fluid_options(material, "paper")
        scheme = "dt ${fluid_dt} scheme limited 0.5"  # Eq. 20-24 as the paper runs them
    lines = [
        f"# generated by `fracnet case setup` (fracnet.cases.setup, version {SETUP_VERSION}):",
        f"# {p.name}: case {request['case']}, specimen {request['specimen']} (seed {p.seed}), "
        f"{p.width:g} x {p.height:g} m, flaw scale {request['flaw_scale']:g}",
        f"# material: {material.name} ({request['material']}), densities x "
        f"{request['density_scale']:g}, fluid model {request['fluid']}",
        f"variable case_name string {p.name}",
        f'variable fluid_options string "{options}"',
        f'variable fluid_scheme string "{scheme}"',
        f"variable density_scale_used equal {request['density_scale']:.10g}",
        f"variable dt_stable equal {dt_stable:.10g}   # sqrt(m_min / k_max), scaled densities",
        f"variable ghost_cutoff equal {cutoff:.6g}",
        f"variable neighbor_skin equal {skin:g}",
        f"variable specimen_width equal {p.width:.10g}",
        f"variable specimen_height equal {p.height:.10g}",
        f"variable radius_max equal {float(spec.r.max()):.10g}",
        f'variable flaw_atoms string "{" ".join(str(int(a)) for a in flaw_atoms)}"',
        f"variable n_flaws equal {len(spec.flaw_cut)}",
        "",
    ]
    return "\n".join(lines)


def setup_case(
    case: str,
    out: str | Path,
    specimen: int = 0,
    material: str | Path | None = None,
    size: float | None = None,
    flaw_scale: float = 1.0,
    plots: bool = True,
    force: bool = False,
    density_scale: float = DENSITY_SCALE,
    fluid: str = "mass",
) -> bool:
    """Write the specimen files, ``case.in`` and ``case.json`` of one run into ``out``.

    Returns ``False`` (and writes nothing) when ``out/case.json`` already records the same
    request and every file is there, ``True`` when the files were (re)generated.
    ``density_scale`` multiplies every density (mass scaling); ``fluid`` is ``"mass"`` or
    ``"paper"`` (:data:`FLUID_MODELS`).
    """
    from fracnet.specimen.build import generate, write_specimen
    from fracnet.specimen.timestep import specimen_stable_step

    out = Path(out)
    material_path = Path(material) if material is not None else CASE_MATERIAL
    if not material_path.is_file():
        raise ValueError(f"material: file {str(material_path)!r} does not exist")
    if fluid not in FLUID_MODELS:
        raise ValueError(f"fluid: must be one of {', '.join(FLUID_MODELS)}, got {fluid!r}")
    mat = scaled_material(load_material(material_path), density_scale)
    request = {
        "version": SETUP_VERSION,
        "case": case,
        "specimen": specimen,
        "material": str(material_path.resolve()),
        "size": size,
        "flaw_scale": float(flaw_scale),
        "density_scale": float(density_scale),
        "fluid": fluid,
    }
    params = case_params(case, specimen, material_path, size, flaw_scale, plots)
    request["size"] = params.width
    record = out / "case.json"
    needed = ("specimen.data", "network.txt", "joints.txt", "coefficients.in", "case.in")
    if not force and record.is_file() and all((out / n).is_file() for n in needed):
        try:
            previous = json.loads(record.read_text()).get("request")
        except json.JSONDecodeError:
            previous = None
        if previous == request:
            return False
    out.mkdir(parents=True, exist_ok=True)
    for name in ("case.in", "case.json"):  # never leave a stale pair behind a failure
        (out / name).unlink(missing_ok=True)
    spec = replace(generate(params), material=mat)  # the scaled densities in every file
    write_specimen(spec, out)
    dt_stable = specimen_stable_step(mat, out).dt
    (out / "case.in").write_text(_case_in(spec, mat, request, dt_stable))
    info = {
        "request": request,
        "name": params.name,
        "flaws": [
            {"centre": list(f.centre), "length": f.length, "width": f.width, "angle": f.angle}
            for f in params.flaws
        ],
        "particles": int(len(spec.x)),
        "pores": int(spec.network.network.n_pores),
        "channels": int(spec.network.network.n_channels),
        "material_name": mat.name,
        "density_scale": float(density_scale),
        "dt_stable": dt_stable,
    }
    record.write_text(json.dumps(info, indent=1) + "\n")
    return True
