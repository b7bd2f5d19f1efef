"""Stable time step: the spring and mass laws, dt_s = sqrt(m/k), and 2/omega_max of the
assembled stiffness against the two-disk closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fracnet.materials import load_material
from fracnet.specimen.datafile import DataFile, write_data
from fracnet.specimen.timestep import (
    disk_mass,
    lab_time_step,
    max_frequency,
    pb_normal_stiffness,
    sj_normal_stiffness,
    specimen_stable_step,
    stable_step,
    stiffness_matrix,
)

TABLE2 = load_material()


def test_spring_and_mass_laws_against_hand_values():
    assert disk_mass(2650.0, 1.0e-3) == pytest.approx(2650 * math.pi * 1e-6)
    # equal radii: (E* + Ebar) t
    assert pb_normal_stiffness(58e9, 46e9, 1e-3, 1e-3) == pytest.approx(104e9)
    # radius ratio 1.2: x 2 min / sum = 2 / 2.2
    assert pb_normal_stiffness(58e9, 46e9, 1e-3, 1.2e-3) == pytest.approx(104e9 * 2 / 2.2)
    # smooth joint: 0.65 x mean(46, 55) GPa / (2R) x 2R
    assert sj_normal_stiffness(0.65, 46e9, 55e9, 1e-3, 1e-3) == pytest.approx(0.65 * 50.5e9)
    assert stable_step(4.0, 1.0) == 2.0
    # the hook: a spring in parallel
    assert stable_step(4.0, 1.0, extra_stiffness=3.0) == 1.0
    for bad in (dict(mass_min=0.0, stiffness_max=1.0), dict(mass_min=1.0, stiffness_max=-1.0)):
        with pytest.raises(ValueError, match="mass_min|stiffness_max"):
            stable_step(**bad)
    with pytest.raises(ValueError, match="extra_stiffness"):
        stable_step(1.0, 1.0, extra_stiffness=-1.0)
    with pytest.raises(ValueError, match="density, radius"):
        disk_mass(-1.0, 1e-3)


def _two_disks(tmp_path, bond_type=3, radius=1.2e-3):
    x = np.array([[0.0, 0.0], [2 * radius, 0.0]])
    r = np.array([radius, radius])
    write_data(
        tmp_path / "specimen.data",
        "two disks",
        x,
        r,
        np.array([1, 1 if bond_type <= 4 else 2]),  # one grain (or two)
        np.array([3, 3]),  # quartz: its parallel bond is type 3
        np.array([2650.0, 2650.0]),
        np.array([[0, 1]]),
        np.array([bond_type]),
        (-0.01, 0.01, -0.01, 0.01, -0.001, 0.001),
        4,
        5,
    )
    return tmp_path


def test_stable_step_of_two_disks_is_sqrt_m_over_k(tmp_path):
    spec = _two_disks(tmp_path)
    s = specimen_stable_step(TABLE2, spec)
    q = TABLE2.minerals[2]
    m = 2650 * math.pi * 1.2e-3**2
    k = q.contact_modulus + q.pb_modulus
    assert s.mass_min == pytest.approx(m)
    assert s.stiffness_max == pytest.approx(k)
    assert s.dt == pytest.approx(math.sqrt(m / k))
    dt, rec = lab_time_step(TABLE2, spec, fraction=0.25)
    assert dt == pytest.approx(0.25 * math.sqrt(m / k)) and rec == s
    with pytest.raises(ValueError, match="fraction"):
        lab_time_step(TABLE2, spec, fraction=1.5)


def test_highest_mode_of_two_bonded_disks_matches_the_closed_form(tmp_path):
    """Two equal disks and one parallel bond: the normal mode omega^2 = 2 kn / m, the
    antisymmetric rotation 2 kb / I, the coupled shear-rotation mode 6 ks / m
    (relative slide against the pair's joint rotation, I = m R^2 / 2, arm R)."""
    from fracnet.specimen.datafile import read_data

    spec = _two_disks(tmp_path)
    data = read_data(spec / "specimen.data")
    K, m, inertia = stiffness_matrix(TABLE2, data)
    q = TABLE2.minerals[2]
    R = 1.2e-3
    kn = q.contact_modulus + q.pb_modulus
    ks = q.contact_modulus / q.contact_stiffness_ratio + q.pb_modulus / q.pb_stiffness_ratio
    kb = q.pb_modulus / (2 * R) * (2 / 3) * R**3
    mass = m[0]
    expected = max(2 * kn / mass, 2 * kb / inertia[0], 6 * ks / mass)
    assert max_frequency(K, m, inertia) ** 2 == pytest.approx(expected, rel=1e-9)
    assert expected == pytest.approx(6 * ks / mass)  # with Table 2 the coupled mode wins
    # six modes: three rigid (zero), the three above
    lam = np.linalg.eigvalsh(
        (np.diag(1 / np.sqrt([mass, mass, inertia[0]] * 2)) @ K.toarray())
        @ np.diag(1 / np.sqrt([mass, mass, inertia[0]] * 2))
    )
    np.testing.assert_allclose(
        np.sort(lam)[3:], np.sort([2 * kn / mass, 2 * kb / inertia[0], 6 * ks / mass]), rtol=1e-9
    )
    assert np.abs(np.sort(lam)[:3]).max() < 1e-6 * expected


def test_bad_specimen_types_are_named(tmp_path):
    spec = _two_disks(tmp_path)
    from fracnet.specimen.datafile import read_data

    d = read_data(spec / "specimen.data")
    bad = DataFile(**{**d.__dict__, "atom_type": np.array([7, 7])})
    from fracnet.specimen.timestep import bond_normal_stiffnesses

    with pytest.raises(ValueError, match="atom types"):
        bond_normal_stiffnesses(TABLE2, bad)
