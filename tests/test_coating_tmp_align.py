"""No coating kernel passes a misaligned 8-byte temporary between its serial part and its parallel loops.

The 2D float64 coating MPM failed on CUDA (H100, 8dea3e4) with CUDA_ERROR_MISALIGNED_ADDRESS in the first
fold: Taichi 1.7.4 hands a value made before a parallel loop to the loop through its global temporary buffer and
appends a vector temporary at the running offset without aligning it, so the fold's float64 sign vector sat at
byte 28 (after seven 4-byte values).  x86 loads it anyway; CUDA does not.  tools/coating_tmp_align.py reads the
offsets from Taichi's IR (print_ir, in a child process); the check is exact: an offset is a multiple of its
element size or it is not.  The first test is the positive control: the old fold's pattern, written as a
standalone kernel, must be flagged (else a broken IR parser would pass everything).
"""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))

from coating_tmp_align import check, misaligned  # noqa: E402


def _bad(kernels):
    return {k["kernel"]: misaligned(k["last"]) for k in kernels if misaligned(k["last"])}


def test_the_detector_flags_the_old_fold_pattern():
    ks, rc, tail = check("repro", "all", "float64", "cpu")
    assert rc == 0, tail
    assert len(ks) == 1
    assert _bad(ks) == {ks[0]["kernel"]: ["f64@28", "f64@36"]}  # the old 2D fold's layout, element by element


def test_grid_kernels_have_aligned_temporaries_float64():
    ks, rc, tail = check("grid", "all", "float64", "cpu")
    assert rc == 0, tail
    launched = {k["launch"] for k in ks}
    # every fold instance the solver uses: x, z (2D), x, y, z (3D) and the slip sides
    assert {"fold(0, 2)", "fold(1, 2)", "fold(0, 3)", "fold(1, 3)", "fold(2, 3)",
            "fold_side(0, 2)", "fold_side(0, 3)", "fold_side(1, 3)"} <= launched
    assert all(k["last"] for k in ks)  # each kernel's temporaries were read
    assert _bad(ks) == {}


@pytest.mark.slow
@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("geometry", ["planar", "axisymmetric", "3d"])
def test_solver_kernels_have_aligned_temporaries(geometry, precision):
    ks, rc, tail = check("solver", geometry, precision, "cpu")
    assert rc == 0, tail
    assert len(ks) >= 11  # clear_grid p2g fold* grid_update g2p jbar_p2g stress_update set_affine_grid gather
    assert _bad(ks) == {}


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["planar", "axisymmetric", "3d"])
def test_solver_kernels_have_aligned_temporaries_cuda_float64(geometry):
    """The same on CUDA's own compile (3D with the unrolled stencils) and a real CUDA sub-step."""
    ks, rc, tail = check("solver", geometry, "float64", "cuda")
    assert rc == 0, tail
    assert len(ks) >= 11
    assert _bad(ks) == {}
