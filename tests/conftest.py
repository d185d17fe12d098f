"""Shared fixtures: CPU device, GPU/slow markers."""
from __future__ import annotations

import os

# Before anything imports numpy: its AVX-512 (x86-64-v4) kernels round exp/log/pow... differently in the last
# bit from the AVX2 ones, and that moves the float64 goldens (tests/golden, made on AVX2 hosts) by 1e-11 and
# flips threshold counters (rayleigh_collapse_compressible: 125 vs 118 alpha floors on an AVX-512 host).  With
# these dispatch targets off, every x86-64 host computes what the goldens' host did; tools/regolden.py does
# the same.  Subprocesses (`gpucav run`, mpiexec) inherit it.  The names are numpy >= 2.4's (what a fresh
# install gets); an older numpy only warns about them (hidden ImportWarning) and keeps its AVX-512 kernels.
os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", "X86_V4 AVX512_ICL AVX512_SPR")

import pytest  # noqa: E402

os.environ.setdefault("MPLBACKEND", "Agg")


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
