"""Shared fixtures: CPU device, GPU/slow markers."""
from __future__ import annotations

import os
import sys

NPY_FEATURES_VAR = "NPY_DISABLE_CPU_FEATURES"
NPY_FEATURES_OFF = "X86_V4 AVX512_ICL AVX512_SPR"
# Before anything imports numpy: its AVX-512 (x86-64-v4) kernels round exp/log/pow... differently in the last
# bit from the AVX2 ones, and that moves the float64 goldens (tests/golden, made on AVX2 hosts) by 1e-11 and
# flips threshold counters (rayleigh_collapse_compressible: 125 vs 118 alpha floors on an AVX-512 host).  With
# these dispatch targets off, every x86-64 host computes what the goldens' host did; tools/regolden.py does
# the same.  Subprocesses (`gpucav run`, mpiexec, sweep workers) inherit it.  The names are numpy >= 2.4's (what
# a fresh install gets); an older numpy only warns about them (hidden ImportWarning) and keeps its AVX-512 kernels.
#
# numpy reads the variable once, at its import.  When something imported numpy before this file (a pytest plugin,
# a site hook) and the variable is not set from outside, setting it here would change only the subprocesses: this
# process keeps its AVX-512 kernels and its subprocesses get the AVX2 ones, so a result computed here and the same
# computed in a subprocess differ in the last bits (sod's exact-solution cell averages: the three keys by which
# tests/test_sweep.py's one-GPU check failed on the H200 / H100, L1_density_error_half_cells 0.009667124296550814
# in the test process vs ...809 in the sweep worker, with the same sign; that numpy came first there is still to
# be confirmed on the GPU machine: this warning says so; tests/test_numpy_dispatch.py reproduces it on the CPU).
# Then the variable is left unset, so that this process and its subprocesses compute the same, and pytest warns
# (export it before pytest for the goldens' kernels).
NUMPY_IMPORTED_FIRST = "numpy" in sys.modules and NPY_FEATURES_VAR not in os.environ
if not NUMPY_IMPORTED_FIRST:
    os.environ.setdefault(NPY_FEATURES_VAR, NPY_FEATURES_OFF)

import pytest  # noqa: E402

os.environ.setdefault("MPLBACKEND", "Agg")


def pytest_configure(config):
    if NUMPY_IMPORTED_FIRST:
        config.issue_config_time_warning(pytest.PytestConfigWarning(
            f"numpy was imported before tests/conftest.py (by a plugin or a site hook), so {NPY_FEATURES_VAR} cannot "
            "reach this process any more; it is left unset so that subprocesses (gpucav run, sweep workers, mpiexec) "
            "use this process's numpy kernels, which on an AVX-512 host are not the goldens' (AVX2) ones.  For those, "
            f"export {NPY_FEATURES_VAR}='{NPY_FEATURES_OFF}' before starting pytest."), stacklevel=2)


@pytest.fixture(scope="session")
def cpu_device():
    from gpucav.device import select

    return select("cpu")


def pytest_collection_modifyitems(config, items):
    try:
        from gpucav.device import cuda_available

        has_cuda = cuda_available()
    except Exception:
        has_cuda = False
    skip_gpu = pytest.mark.skip(reason="needs a CUDA device")
    for item in items:
        if "gpu" in item.keywords and not has_cuda:
            item.add_marker(skip_gpu)
