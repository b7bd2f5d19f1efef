"""The stable time step of a bonded-disk specimen, from its material and its particles.

Velocity Verlet (``fix nve/sphere``) is stable while dt < 2 / omega_max, omega_max the
highest natural frequency of the linearised specimen.  Two estimates:

* :func:`stable_step` (the one the laboratory scales): dt_s = sqrt(m_min / k_max), the
  smallest disk mass against the stiffest bond's normal spring (contact plus parallel bond,
  or smooth joint), as PFC-style codes estimate it.  The decks run at
  ``fraction x dt_s`` (:data:`DT_FRACTION`, set by the convergence study of
  ``make validate``, docs/lab.md).  ``extra_stiffness`` adds a spring in parallel to the
  stiffest bond: the hook for the fluid of ``fix pore/network`` with the pore-volume term,
  which acts on a disk as a spring of about Kf A^2 / Vd (physics-notes, an external
  reference note: docs/architecture.md; the fluid's own value: docs/physics-fluid.md).
* :func:`critical_step` (the check): 2 / omega_max from the assembled stiffness and mass
  matrices of the intact specimen (translation and rotation of every disk, every bond's
  normal, shear and bending springs, ``scipy.sparse.linalg.eigsh``).  Rotation matters: for
  two equal disks and stiffness ratio 1.5 the coupled shear-rotation mode has
  omega^2 = 6 k_s / m = 4 k_n / m, above the normal mode's 2 k_n / m
  (``tests/python/test_specimen_timestep.py``).

Units: SI, plane strain with unit thickness (team convention): masses per metre, springs in
N/m per metre.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from fracnet.bonds import THICKNESS
from fracnet.materials import Material

#: Fraction of dt_s = sqrt(m_min / k_max) the laboratory runs at (docs/lab.md).
DT_FRACTION = 0.25


def disk_mass(density, radius, thickness: float = THICKNESS):
    """Mass of a disk, rho pi R^2 t (kg; per metre in 2D)."""
    rho = np.asarray(density, dtype=float)
    r = np.asarray(radius, dtype=float)
    if (rho <= 0).any() or (r <= 0).any() or not thickness > 0:
        raise ValueError("density, radius, thickness: must be > 0")
    out = rho * math.pi * r**2 * thickness
    return float(out) if out.ndim == 0 else out


def pb_normal_stiffness(
    contact_modulus: float,
    pb_modulus: float,
    r1,
    r2,
    radius_multiplier: float = 1.0,
    thickness: float = THICKNESS,
):
    """Normal spring of an intact parallel bond with its contact (docs/bonds.md):
    E* 2 min(R) t / (R1 + R2) + (Ebar / (R1 + R2)) 2 lambda min(R) t."""
    r1, r2 = np.asarray(r1, dtype=float), np.asarray(r2, dtype=float)
    rmin = np.minimum(r1, r2)
    out = (contact_modulus + radius_multiplier * pb_modulus) * 2.0 * rmin * thickness / (r1 + r2)
    return float(out) if out.ndim == 0 else out


def sj_normal_stiffness(
    factor: float,
    pb_modulus_a,
    pb_modulus_b,
    r1,
    r2,
    radius_multiplier: float = 1.0,
    thickness: float = THICKNESS,
):
    """Normal spring of an intact smooth joint with the ``pb`` stiffness reference
    (docs/bonds.md): factor x mean(Ebar_A, Ebar_B) / (R1 + R2) x 2 lambda min(R) t."""
    r1, r2 = np.asarray(r1, dtype=float), np.asarray(r2, dtype=float)
    ebar = 0.5 * (np.asarray(pb_modulus_a, dtype=float) + np.asarray(pb_modulus_b, dtype=float))
    out = factor * ebar / (r1 + r2) * 2.0 * radius_multiplier * np.minimum(r1, r2) * thickness
    return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class StableStep:
    """dt_s = sqrt(m_min / (k_max + extra)) and what it is made of (SI)."""

    dt: float
    mass_min: float
    stiffness_max: float  # stiffest bond's normal spring (N/m)
    extra_stiffness: float  # the hook: e.g. the fluid spring Kf A^2 / Vd
    radius_min: float

    def to_dict(self) -> dict:
        return asdict(self)


def stable_step(mass_min: float, stiffness_max: float, extra_stiffness: float = 0.0) -> float:
    """sqrt(m / (k + extra)): the characteristic step of a disk on its stiffest spring."""
    if not (mass_min > 0 and math.isfinite(mass_min)):
        raise ValueError(f"mass_min: must be a finite mass > 0, got {mass_min}")
    if not (stiffness_max > 0 and math.isfinite(stiffness_max)):
        raise ValueError(f"stiffness_max: must be a finite stiffness > 0, got {stiffness_max}")
    if not (extra_stiffness >= 0 and math.isfinite(extra_stiffness)):
        raise ValueError(f"extra_stiffness: must be finite and >= 0, got {extra_stiffness}")
    return math.sqrt(mass_min / (stiffness_max + extra_stiffness))


def _arrays(material: Material, data):
    n_min = len(material.minerals)
    typ = np.asarray(data.atom_type, dtype=np.int64)
    if typ.min() < 1 or typ.max() > n_min:
        raise ValueError(
            f"specimen: atom types {typ.min()}..{typ.max()} but the material has {n_min} minerals"
        )
    rho = np.array([m.density for m in material.minerals])[typ - 1]
    return typ, rho


def bond_normal_stiffnesses(material: Material, data) -> np.ndarray:
    """Normal spring of every bond of a specimen data file (``fracnet.specimen.datafile``)."""
    typ, _ = _arrays(material, data)
    n_min = len(material.minerals)
    a, b = data.bonds[:, 0] - 1, data.bonds[:, 1] - 1
    r1, r2 = data.radius[a], data.radius[b]
    bt = np.asarray(data.bond_type)
    emod = np.array([m.contact_modulus for m in material.minerals])
    ebar = np.array([m.pb_modulus for m in material.minerals])
    k = np.zeros(len(bt))
    pb = bt <= n_min
    k[pb] = pb_normal_stiffness(emod[bt[pb] - 1], ebar[bt[pb] - 1], r1[pb], r2[pb])
    sj = bt == n_min + 1
    k[sj] = sj_normal_stiffness(
        material.smooth_joint.normal_stiffness_factor,
        ebar[typ[a[sj]] - 1],
        ebar[typ[b[sj]] - 1],
        r1[sj],
        r2[sj],
    )
    if not (pb | sj).all():
        raise ValueError(f"specimen: bond types above {n_min + 1} (open types) in the data file")
    return k


def specimen_stable_step(
    material: Material, specimen: str | Path, extra_stiffness: float = 0.0
) -> StableStep:
    """dt_s of a specimen directory (``specimen.data``) with ``material``.

    Parameters
    ----------
    material : Material
    specimen : path
        Directory with ``specimen.data`` (generator output or a cut disk / SCB).
    extra_stiffness : float
        A spring in parallel with the stiffest bond (N/m): the fluid's, where the fluid is on.
    """
    from fracnet.specimen.datafile import read_data

    data = read_data(Path(specimen) / "specimen.data")
    _, rho = _arrays(material, data)
    if not len(data.bonds):
        raise ValueError(f"specimen: {specimen} has no bonds")
    m = disk_mass(rho, data.radius)
    k = bond_normal_stiffnesses(material, data)
    k_max = float(k.max())
    return StableStep(
        dt=stable_step(float(m.min()), k_max, extra_stiffness),
        mass_min=float(m.min()),
        stiffness_max=k_max,
        extra_stiffness=float(extra_stiffness),
        radius_min=float(data.radius.min()),
    )


def lab_time_step(
    material: Material,
    specimen: str | Path,
    fraction: float = DT_FRACTION,
    extra_stiffness: float = 0.0,
) -> tuple[float, StableStep]:
    """The time step of a laboratory run, ``fraction x dt_s``, and dt_s's record."""
    if not 0 < fraction <= 1:
        raise ValueError(f"fraction: must be in (0, 1], got {fraction}")
    s = specimen_stable_step(material, specimen, extra_stiffness)
    return fraction * s.dt, s


def stiffness_matrix(material: Material, data, normals: dict | None = None):
    """Sparse stiffness matrix (3 DOF per disk: x, y, rotation) of the intact bonds.

    Each bond contributes its normal spring along the centre line (a smooth joint: along
    its joint normal, from ``normals`` {(id_a, id_b): (nx, ny)} when given), its shear
    spring at the contact point (arms R_a, R_b, the kinematics of docs/bonds.md) and, for a
    parallel bond, its bending spring kbar_n Ibar.  Returns ``(K, mass, inertia)``.
    """
    from scipy.sparse import coo_matrix

    typ, rho = _arrays(material, data)
    n_min = len(material.minerals)
    r = np.asarray(data.radius, dtype=float)
    m = disk_mass(rho, r)
    inertia = 0.5 * m * r**2
    a, b = data.bonds[:, 0] - 1, data.bonds[:, 1] - 1
    bt = np.asarray(data.bond_type)
    x = np.asarray(data.x, dtype=float)
    d = x[b] - x[a]
    dist = np.hypot(d[:, 0], d[:, 1])
    e = d / dist[:, None]
    t = np.column_stack([-e[:, 1], e[:, 0]])
    r1, r2 = r[a], r[b]
    rmin, rsum = np.minimum(r1, r2), r1 + r2
    kn = bond_normal_stiffnesses(material, data)
    emod = np.array([mm.contact_modulus for mm in material.minerals])
    ebar = np.array([mm.pb_modulus for mm in material.minerals])
    kap = np.array([mm.contact_stiffness_ratio for mm in material.minerals])
    kapb = np.array([mm.pb_stiffness_ratio for mm in material.minerals])
    ks = np.zeros(len(bt))
    kb = np.zeros(len(bt))
    pb = bt <= n_min
    i = bt[pb] - 1
    ks[pb] = (emod[i] / kap[i] + ebar[i] / kapb[i]) * 2.0 * rmin[pb] * THICKNESS / rsum[pb]
    kb[pb] = ebar[i] / rsum[pb] * (2.0 / 3.0) * rmin[pb] ** 3 * THICKNESS
    sj = ~pb
    ta, tb = typ[a[sj]] - 1, typ[b[sj]] - 1
    ks[sj] = (
        material.smooth_joint.shear_stiffness_factor
        * 0.5
        * (ebar[ta] / kapb[ta] + ebar[tb] / kapb[tb])
        / rsum[sj]
        * 2.0
        * rmin[sj]
        * THICKNESS
    )
    n_dir = e.copy()
    if normals:
        ids = data.bonds
        for k in np.flatnonzero(sj):
            key = (int(min(ids[k])), int(max(ids[k])))
            if key in normals:
                nv = np.asarray(normals[key], dtype=float)
                n_dir[k] = nv if nv @ e[k] >= 0 else -nv
    s_dir = np.column_stack([-n_dir[:, 1], n_dir[:, 0]])
    gap = dist - rsum
    da, db = r1 + 0.5 * gap, r2 + 0.5 * gap
    # relative displacement at the contact: u_b - u_a - (d_a th_a + d_b th_b) t
    rows, cols, vals = [], [], []
    for spring, g_dir in ((kn, n_dir), (ks, s_dir)):
        rot = (g_dir * t).sum(1)  # the rotations move the contact point along t
        g = np.zeros((len(bt), 6))
        g[:, 0:2], g[:, 3:5] = -g_dir, g_dir
        g[:, 2], g[:, 5] = -da * rot, -db * rot
        _add(rows, cols, vals, a, b, g, spring)
    g = np.zeros((len(bt), 6))
    g[:, 2], g[:, 5] = -1.0, 1.0
    _add(rows, cols, vals, a, b, g, kb)
    n = 3 * len(r)
    K = coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    ).tocsr()
    return K, m, inertia


def _add(rows, cols, vals, a, b, g, spring) -> None:
    idx = np.column_stack([3 * a, 3 * a + 1, 3 * a + 2, 3 * b, 3 * b + 1, 3 * b + 2])
    ke = spring[:, None, None] * g[:, :, None] * g[:, None, :]
    rows.append(np.repeat(idx, 6, axis=1).ravel())
    cols.append(np.tile(idx, (1, 6)).ravel())
    vals.append(ke.reshape(len(spring), 36).ravel())


def max_frequency(K, mass, inertia) -> float:
    """omega_max of K u = omega^2 M u, M = diag(m, m, I) per disk."""
    from scipy.sparse import diags
    from scipy.sparse.linalg import eigsh

    w = 1.0 / np.sqrt(np.column_stack([mass, mass, inertia]).ravel())
    A = diags(w) @ K @ diags(w)
    if A.shape[0] <= 6:
        lam = float(np.linalg.eigvalsh(A.toarray()).max())
    else:
        lam = float(eigsh(A, k=1, which="LA", return_eigenvectors=False, tol=1e-6)[0])
    return math.sqrt(max(lam, 0.0))


def critical_step(material: Material, specimen: str | Path) -> float:
    """2 / omega_max of the intact specimen in ``specimen`` (``specimen.data``, ``joints.txt``)."""
    from fracnet.specimen.datafile import read_data
    from fracnet.specimen.joints import read_joints

    d = Path(specimen)
    data = read_data(d / "specimen.data")
    normals = None
    if (d / "joints.txt").is_file():
        j = read_joints(d / "joints.txt")
        normals = {
            (int(min(p)), int(max(p))): tuple(nv)
            for p, nv in zip(j.pairs.tolist(), j.normals.tolist(), strict=True)
        }
    K, m, inertia = stiffness_matrix(material, data, normals)
    return 2.0 / max_frequency(K, m, inertia)
