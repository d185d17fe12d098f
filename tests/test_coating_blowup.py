"""A NaN in the MPM coating stops the run at once with a BlowUp (fig32-blowup notes, /work/notes/fig32-blowup.md).

Before the fix a NaN particle velocity was invisible to the driver: ``atomic_max`` drops a NaN operand, so
``vmax`` stayed finite, and g2p's grid clamp put the NaN particle at (1e-3 dx, -2 dx), which the Figs. 32-35
GPU run (6091624) drew as pit spikes 2 dx below the substrate while the NaN spread for many fluid steps.
"""
from __future__ import annotations

import numpy as np
import pytest

from gpucav.coating.options import (CoatingConfig, Geometry, LoadConfig, MaterialConfig, MaterialModel, Preset,
                                    Temporal)
from gpucav.contracts import BlowUp


def _mpm(cpu_device):
    from gpucav.coating.solver import CoatingMPM

    cfg = CoatingConfig(geometry=Geometry.AXISYMMETRIC, thickness=40e-6, width=80e-6, cells_across=6,
                        material=MaterialConfig(model=MaterialModel.JOHNSON_COOK, preset=Preset.VS),
                        load=LoadConfig(amplitude=10e6, radius=30e-6, temporal=Temporal.HALF_SINE, duration=0.2e-6))
    m = CoatingMPM(cfg, cpu_device)
    m.advance(0.0, 2e-9)  # a few healthy sub-steps first
    return m


def test_nan_velocity_stops_the_next_advance(cpu_device):
    m = _mpm(cpu_device)
    v = m.v.to_numpy()
    v[5] = np.nan
    m.v.from_numpy(v)
    m.substep(1e-11, 0.0)  # spreads to the neighbours through the grid; x is clamped, so it stays finite
    assert np.isfinite(m.x.to_numpy()).all() and not np.isfinite(m.v.to_numpy()).all()
    assert not np.isfinite(m.vmax.to_numpy()[0])  # was the finite max of the other particles before the fix
    with pytest.raises(BlowUp, match="non-finite particle velocity"):
        m.advance(2e-9, 2e-9)


def test_nan_inside_an_advance_stops_before_it_returns(cpu_device):
    """A NaN born in a sub-step (here a NaN stress) raises at the end of that advance, so the coupling loop
    never hands a NaN surface velocity to the fluid's wall (the device exchange does not check it)."""
    m = _mpm(cpu_device)
    tau = m.tau.to_numpy()
    tau[5] = np.nan
    m.tau.from_numpy(tau)
    with pytest.raises(BlowUp, match=r"non-finite particle velocity .*particles, one starting at x0"):
        m.advance(2e-9, 2e-9)


@pytest.mark.gpu
def test_nan_velocity_stops_the_next_advance_on_cuda():
    """The same on CUDA, where g2p's non-finite test (the float's exponent bits) must survive the CUDA build."""
    from gpucav.device import cuda_available, select

    if not cuda_available():
        pytest.skip("needs a CUDA device")
    test_nan_velocity_stops_the_next_advance(select("cuda"))
