"""LAMMPS reads a generated specimen (data file + coefficients.in) and runs bpm/rotational bonds."""

import sys
from pathlib import Path

import numpy as np
import pytest

from fracnet.run import run_lammps
from fracnet.specimen.build import generate, write_specimen
from fracnet.specimen.flaws import Flaw
from fracnet.specimen.params import SpecimenParams

DECK = """\
units si
dimension 2
boundary f f p
atom_style bpm/sphere
newton on off
read_data specimen.data
include coefficients.in
neighbor 2.0e-4 bin
timestep 5.0e-8
fix integrate all nve/bpm/sphere disc
fix plane all enforce2d
compute bl all property/local batom1 batom2 btype
dump atoms all custom 1 atoms.dump id mol type radius mass x y
dump_modify atoms sort id format float %.17g
dump bonds all local 1 bonds.dump c_bl[1] c_bl[2] c_bl[3]
run 0
undump atoms
undump bonds
# a small extension along x loads the bonds (their reference state is now stored)
velocity all ramp vx -0.01 0.01 x 0.0 0.04 units box
variable nb equal bonds
thermo_style custom step ke v_nb
thermo_modify format float %.15g
thermo 100
run 200
print "FINAL ke $(ke:%.15g) bonds ${nb}"
"""


@pytest.fixture(scope="module")
def specimen_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("lmp_specimen")
    p = SpecimenParams(
        name="lmp",
        width=0.04,
        height=0.04,
        seed=21,
        box_margin=0.005,
        plots=False,
        bond_model="bpm/rotational",
        flaws=(Flaw(centre=(0.02, 0.02), length=0.01, angle=60.0),),
    )
    spec = generate(p)
    write_specimen(spec, out)
    (out / "in.specimen").write_text(DECK)
    return out, spec


def _final(proc):
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("FINAL")][-1]
    words = line.split()
    return float(words[2]), int(words[4])


def test_lammps_reads_the_specimen_and_runs(specimen_dir):
    out, spec = specimen_dir
    proc = run_lammps("in.specimen", cwd=out, timeout=300)
    # atoms as written: molecule = grain, type = mineral, radius, 2D mass rho pi r^2, position
    a = np.loadtxt(out / "atoms.dump", skiprows=9)
    np.testing.assert_array_equal(a[:, 0], np.arange(1, len(spec.r) + 1))
    np.testing.assert_array_equal(a[:, 1], spec.grains.grain_of_disk)
    np.testing.assert_array_equal(a[:, 2], spec.atom_type)
    np.testing.assert_allclose(a[:, 3], spec.r, rtol=1e-15)
    rho = np.array([m.density for m in spec.material.minerals])[spec.atom_type - 1]
    np.testing.assert_allclose(a[:, 4], rho * np.pi * spec.r**2, rtol=1e-12)
    np.testing.assert_allclose(a[:, 5:7], spec.x, rtol=0, atol=1e-15)
    # bonds with their types
    b = np.loadtxt(out / "bonds.dump", skiprows=9).astype(np.int64)
    got = {(min(i, j), max(i, j)): t for i, j, t in b.tolist()}
    want = {
        (i + 1, j + 1): int(t)
        for (i, j), t in zip(spec.bonds.tolist(), spec.bond_type, strict=True)
    }
    assert got == want
    ke, nbonds = _final(proc)
    assert nbonds == len(spec.bonds)  # no bond breaks under this tiny strain
    assert 0.0 < ke < 1.0
    assert "ERROR" not in proc.stdout


@pytest.mark.mpi
def test_one_and_two_ranks_agree(specimen_dir):
    out, _ = specimen_dir
    one = _final(run_lammps("in.specimen", cwd=out, log="log.1", timeout=300))
    two = _final(run_lammps("in.specimen", nprocs=2, cwd=out, log="log.2", timeout=300))
    # bonded and contacting disks on 1 and 2 ranks agree to round-off (later, round-off
    # decides the step at which a new unbonded contact closes, and the runs drift apart)
    assert one[1] == two[1]
    assert two[0] == pytest.approx(one[0], rel=1e-12)


GBM_DECK = """\
units si
dimension 2
boundary f f p
atom_style bpm/sphere
newton on off
read_data specimen.data extra/bond/types 5
include coefficients.in
neighbor 2.0e-4 bin
timestep 2.0e-8
fix integrate all nve/sphere disc
fix plane all enforce2d
fix damp all damping/cundall 0.7 0.7
run 0
velocity all ramp vx -0.01 0.01 x 0.0 0.04 units box
variable nb equal bonds
thermo_style custom step ke v_nb
thermo_modify format float %.15g
thermo 100
run 200
print "FINAL ke $(ke:%.15g) bonds ${nb}"
"""


@pytest.fixture(scope="module")
def gbm_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("lmp_gbm")
    p = SpecimenParams(
        name="gbm",
        width=0.04,
        height=0.04,
        seed=21,
        box_margin=0.005,
        plots=False,
        bond_model="gbm/2d",
        flaws=(Flaw(centre=(0.02, 0.02), length=0.01, angle=60.0),),
    )
    spec = generate(p)
    write_specimen(spec, out)
    (out / "in.gbm").write_text(GBM_DECK)
    return out, spec


def test_gbm2d_bond_style_reads_the_specimen_and_its_joints(gbm_dir):
    """The same files drive our bond style gbm/2d: joints.txt gives every smooth joint its
    normal (gbm/2d stops with an error otherwise) and the run keeps every bond."""
    out, spec = gbm_dir
    text = (out / "coefficients.in").read_text()
    assert "bond_style gbm/2d joints ${fracnet_joints}" in text
    proc = run_lammps("in.gbm", cwd=out, timeout=300)
    ke, nbonds = _final(proc)
    assert nbonds == len(spec.bonds)
    assert 0.0 < ke < 1.0


@pytest.mark.mpi
def test_gbm2d_one_and_two_ranks_agree(gbm_dir):
    out, _ = gbm_dir
    one = _final(run_lammps("in.gbm", cwd=out, log="log.g1", timeout=300))
    two = _final(run_lammps("in.gbm", nprocs=2, cwd=out, log="log.g2", timeout=300))
    assert one[1] == two[1]
    assert two[0] == pytest.approx(one[0], rel=1e-10)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(pytest.main([str(Path(__file__))]))
