"""Viscous r-z on MPI ranks (review-s9): the viscous kernels' halo gradients (kernels/fluid/viscous.py
viscous_halo_gradients), the axis side and the hoop term under a real split in r and z give the one-rank state
bit for bit.  tests/test_mpi.py covers viscous 3D on 2 ranks; this is the 2D axisymmetric path, on a 2 x 2
decomposition (4 ranks, so both axes have an internal side).  Tolerance: none, the same operations on the same
values (the ghost's gradient from halo values equals the far block's own)."""
import numpy as np
import pytest

from test_mpi import global_q, pytestmark, run, summary  # noqa: F401 (pytestmark: skip without MPI)

VISC_RZ = ["--set", "fluid.viscous=true", "--set", "fluid.materials.0.viscosity=0.5",
           "--set", "fluid.materials.1.viscosity=0.05", "--set", "time.t_end=2e-8", "--set", "output.vtk_frames=0",
           "--set", "fluid.axes.0.cells=24", "--set", "fluid.axes.1.cells=24"]


@pytest.mark.slow
def test_viscous_rz_four_ranks_bitwise(tmp_path):
    one = run(1, "rayleigh_collapse_compressible", tmp_path / "one", *VISC_RZ)
    four = run(4, "rayleigh_collapse_compressible", tmp_path / "four", *VISC_RZ)
    assert summary(four) == summary(one)
    assert np.array_equal(global_q(four / "checkpoints" / "final.h5"), global_q(one / "checkpoints" / "final.h5"))
