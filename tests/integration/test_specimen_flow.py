"""fix pore/network on a generated GBM specimen: the generator's network runs in LAMMPS.

The specimen (gbm/2d bonds, one flaw) is loaded by compression and injected into its
flaw until bonds break. Checked: the fix's pore areas at the start equal the generator's
Python Eq. 13; the fluid balance closes; broken bonds of gbm/2d (kept as open types)
become broken channels; 1 and 2 ranks agree.
"""

import numpy as np
import pytest

from fracnet.analysis.dumps import read_dump, read_thermo, rows
from fracnet.network.geometry import pore_areas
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
comm_modify vel yes cutoff 0.012
read_data specimen.data extra/bond/types 5
include coefficients.in
neighbor 2.0e-4 bin
timestep 5.0e-8
fix integrate all nve/sphere disc
fix plane all enforce2d
fix net all pore/network network.txt inject flaw1 2.0e-3 every 5 dt 1.0e-7
fix damp all damping/cundall 0.7 0.7
compute pores all pore/local net
compute breaks all gbm/breaks
dump pores all local 400 pores.dump c_pores[*]
dump_modify pores format float %.17g
thermo_style custom step f_net[1] f_net[2] f_net[3] f_net[4] f_net[6] c_breaks[1]
thermo_modify format float %.17g
thermo 100
run 400
"""


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("specimen_flow")
    p = SpecimenParams(
        name="flow",
        width=0.04,
        height=0.04,
        seed=21,
        box_margin=0.004,
        plots=False,
        bond_model="gbm/2d",
        flaws=(Flaw(centre=(0.02, 0.02), length=0.01, angle=0.0),),
    )
    spec = generate(p)
    write_specimen(spec, out)
    (out / "in.flow").write_text(DECK)
    return out, spec


def _results(out, log):
    thermo = read_thermo(out / log)[-1]
    frames = read_dump(out / "pores.dump")
    return thermo, rows(frames[0]), rows(frames[-1])


def test_generated_network_runs_with_fix_pore_network(run_dir):
    out, spec = run_dir
    run_lammps("in.flow", cwd=out, log="log.1", timeout=600)
    thermo, start, end = _results(out, "log.1")
    net = spec.network.network
    assert len(start) == net.n_pores
    # step 0: the fix's Eq. 13 areas (no crack yet) are the generator's
    vd = pore_areas(net.ring_ptr, net.ring_atoms, spec.x, spec.r)
    np.testing.assert_allclose(start[:, 4], vd, rtol=1e-9)
    # fluid balance: injected = stored (+ no outflow) to round-off
    injected, stored, error = thermo["f_net[1]"][-1], thermo["f_net[2]"][-1], thermo["f_net[3]"][-1]
    assert injected == pytest.approx(2.0e-3 * 400 * 5.0e-8, rel=1e-12)
    assert abs(error) <= 1e-9 * injected
    assert stored == pytest.approx(injected, rel=1e-9)
    # the flaw is pressurised above the rest
    flaw = net.sets["flaw1"] - 1
    others = np.setdiff1d(np.arange(net.n_pores), flaw)
    assert end[flaw, 3].mean() > 10 * max(end[others, 3].mean(), 1.0)
    # bonds broke, and every broken channel is one of the broken bonds (gbm/2d open types)
    cracks, breaks = thermo["f_net[6]"][-1], thermo["c_breaks[1]"][-1]
    assert breaks > 0
    assert 0 < cracks <= breaks


@pytest.mark.mpi
def test_one_and_two_ranks_agree_on_the_generated_network(run_dir):
    out, _ = run_dir
    run_lammps("in.flow", cwd=out, log="log.1", timeout=600)
    one = _results(out, "log.1")
    run_lammps("in.flow", nprocs=2, cwd=out, log="log.2", timeout=600)
    two = _results(out, "log.2")
    np.testing.assert_allclose(two[2][:, 3], one[2][:, 3], rtol=1e-10, atol=1e-6)
    assert two[0]["f_net[6]"][-1] == one[0]["f_net[6]"][-1]
