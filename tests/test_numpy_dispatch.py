"""tests/conftest.py turns numpy's AVX-512 kernels off (NPY_DISABLE_CPU_FEATURES) for the test process and its
subprocesses; these check that the test process and a subprocess then compute host-side numpy results bit for bit
alike, also when numpy was imported before conftest.py (by a pytest plugin or a site hook).

Found through tests/test_sweep.py's one-GPU check (H200 at 6091624, H100 at 962dced): the sweep worker's sod
point (a spawned subprocess) and the same point run in the test process differed only in
L1_density_error_half_cells (0.009667124296550809 vs ...814) and the two orders computed from it, while a fluid
run on CUDA repeats bitwise in one process and across processes (tools/cuda_repeat_check.py).  The three keys
are the ones that move with numpy's kernels: the exact Riemann solution's cell averages (numpy exp / log in the
rarefaction fan) on the N/2 grid round differently in the last bit on numpy's AVX-512 and AVX2 kernels.  On this
project's AVX-512 CPU host, sod at cfl 0.4 and 0.5 with and without the variable differs in exactly these three
keys (4e-16 relative) and in nothing else, and a CPU copy of the sweep check fails the same way when a pytest
plugin imports numpy first: numpy reads the variable once, at its import, so such a test process kept the
AVX-512 kernels while its subprocesses, which inherit the variable conftest set, took the AVX2 ones.  The sign
matches too (AVX2 minus AVX-512 is -2e-18 in the N/2 error, one cell's average; the worker's value is the smaller
one).  That something imported numpy before conftest.py on the GPU machine is the one step not yet seen there:
conftest now warns when it happens.

The second check needs a host whose numpy computes the fingerprint differently with and without the variable (an
AVX-512 x86-64 CPU and numpy >= 2.4); elsewhere it is skipped, since no dispatch difference can show there.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

VAR = "NPY_DISABLE_CPU_FEATURES"
OFF = "X86_V4 AVX512_ICL AVX512_SPR"  # the value tests/conftest.py sets
# The quantity that differed: sod's exact cell averages on the N/2 = 100-cell grid at t = 0.25 (what
# gpucav.fluid.reports._grid_convergence compares the coarse run with), fingerprinted bit for bit.
FINGERPRINT = textwrap.dedent("""
    import hashlib
    import numpy as np
    from gpucav.verification.eos_numpy import StiffenedGas
    from gpucav.verification.riemann import State, solve_stiffened

    def fingerprint():
        gas = StiffenedGas(1.4)
        sol = solve_stiffened(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), gas, gas)
        ex = sol.cell_averages(np.linspace(0.0, 1.0, 101), 0.25, 0.5)
        return hashlib.sha256(b"".join(ex[k].tobytes() for k in sorted(ex))).hexdigest()
""")
# the inner pytest run's test (next to a copy of tests/conftest.py): this process against a subprocess
INNER_TEST = FINGERPRINT + textwrap.dedent("""
    import subprocess, sys

    def test_inner():
        here = fingerprint()
        code = open(__file__.replace("test_inner.py", "fp.py")).read() + "print(fingerprint())"
        child = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
        print(f"\\nFINGERPRINT {here}")
        assert here == child
""")


def _env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k != VAR}  # (this process's conftest set it)
    env.update(extra)
    return env


def _fingerprint(env: dict) -> str:
    out = subprocess.run([sys.executable, "-c", FINGERPRINT + "print(fingerprint())"], env=env, capture_output=True,
                         text=True, check=True)
    return out.stdout.strip()


def _here() -> str:
    ns: dict = {}
    exec(FINGERPRINT, ns)
    return ns["fingerprint"]()


def test_this_process_and_a_subprocess_compute_alike():
    """The property the sweep check needs, in this very run: the test process and a subprocess that inherits its
    environment (as gpucav run, mpiexec and the sweep's spawned workers do) give the same bits."""
    assert _here() == _fingerprint(dict(os.environ))


def test_the_same_when_numpy_was_imported_before_conftest(tmp_path):
    """A pytest run whose numpy a plugin imported before conftest.py: this process and its subprocess still
    compute alike, on the native kernels (before the fix conftest set the variable anyway, and the inner assert
    failed: this process on the AVX-512 kernels, its subprocess on the AVX2 ones); pytest warns."""
    # this process runs the AVX2 kernels when the variable reached its numpy (conftest's normal case)
    avx2 = _here() if os.environ.get(VAR) == OFF else _fingerprint(_env(**{VAR: OFF}))
    native = _fingerprint(_env())
    if native == avx2:
        pytest.skip("this host's numpy computes the fingerprint alike with and without its AVX-512 kernels")
    shutil.copy(Path(__file__).with_name("conftest.py"), tmp_path / "conftest.py")
    (tmp_path / "fp.py").write_text(FINGERPRINT)
    (tmp_path / "test_inner.py").write_text(INNER_TEST)
    (tmp_path / "np_preload.py").write_text("import numpy  # noqa: F401\n")
    args = [sys.executable, "-m", "pytest", "-q", "-s", "-p", "no:cacheprovider", "--rootdir", str(tmp_path),
            "-p", "np_preload", str(tmp_path / "test_inner.py")]  # np_preload: imports numpy before conftest.py
    r = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True,
                       env=_env(PYTHONPATH=os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])))
    found = [ln.split()[1] for ln in r.stdout.splitlines() if ln.startswith("FINGERPRINT ")]
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert found == [native]  # the preloaded numpy's own (native) kernels, in both processes
    assert "numpy was imported before tests/conftest.py" in r.stdout + r.stderr  # and the run says so
