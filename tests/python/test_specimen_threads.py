"""The same seed gives the same specimen whatever the BLAS thread count of the machine.

Without ``threadpool_limits`` in ``generate`` the 20 x 20 cm packing differs in its last
digits between OPENBLAS_NUM_THREADS=1 and 2 (measured), and cracking amplifies that.
"""

import os
import subprocess
import sys

from fracnet.materials import DEFAULT_MATERIAL

PROBE = """
import hashlib
from dataclasses import replace
from fracnet.specimen.build import generate
from fracnet.specimen.params import load_params
p = replace(load_params({path!r}), flaws=(), plots=False)
s = generate(p)
print(hashlib.sha1(s.x.tobytes() + s.r.tobytes() + s.bonds.tobytes()).hexdigest())
"""


def _digest(threads: int, path: str) -> str:
    env = dict(os.environ, OPENBLAS_NUM_THREADS=str(threads), OMP_NUM_THREADS=str(threads))
    out = subprocess.run(
        [sys.executable, "-c", PROBE.format(path=path)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    )
    return out.stdout.strip()


def test_specimen_does_not_depend_on_blas_threads():
    case_a = str(DEFAULT_MATERIAL.parents[1] / "specimens" / "case_A.toml")
    one, two = _digest(1, case_a), _digest(2, case_a)
    assert len(one) == 40
    assert one == two
