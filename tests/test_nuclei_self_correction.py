"""The two-way nuclei's self-correction with the kernel width's rate (nuclei.self_correction_width_rate, issue 12).

sigma = kernel_width max(dx_ref, R): above dx_ref the Gaussian a nucleus deposits widens and narrows with R, and
the potential of that smoothed source changes with sigma too.  Its mean over the sampling Gaussian adds
-rho R^2 R' sigma' / (2 sigma) / (sigma sqrt(pi)) = -rho R R'^2 / (2 sigma sqrt(pi)) to the bubble's own field in
p_enc (kernels/nuclei/dynamics.py correct_pressure); docs/notes/issue12-after-down.md measures what it does to the
nucleus after the way back of nuclei_conversion.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from gpucav import cases
from gpucav.schema import ConfigError
from gpucav.nuclei.options import NucleiConfig
from gpucav.nuclei.solver import GridInfo, LiquidProps, NucleiSolver

DX = 1e-6
RHO, C = 1000.0, 1483.0


def corrected(R: float, Rd: float, Rdd: float, width_rate: bool, device: str = "cpu") -> tuple[float, float]:
    """(pself, sigma) of one nucleus after one correction at lag 0 (the incompressible value itself)."""
    g = GridInfo((0.0, 0.0, 0.0), (16 * DX,) * 3, (16, 16, 16), (2, 2, 2), (0,) * 6)
    cfg = NucleiConfig(move=False, correction_lag=0.0, kernel_width=1.5, self_correction_width_rate=width_rate)
    s = NucleiSolver(cfg, LiquidProps(RHO, C, 0.0, 0.0, 0.0), g, capacity=1, device=device)
    s.add(np.array([[8 * DX] * 3]), np.array([R]), np.zeros((1, 3)), np.array([1e6]))
    h = s.host_state()
    h["Rd"][0], h["Rdd"][0] = Rd, Rdd
    s.load_host_state(h)
    s.prepare()
    s.p_new.assign(np.array([5e6]))
    s._correct_sample(1e-9)
    return float(s.pself.numpy()[0]), float(s.sigma.numpy()[0])


@pytest.mark.parametrize("device", ["cpu", pytest.param("cuda", marks=pytest.mark.gpu)])
@pytest.mark.parametrize("Rd,Rdd", [(-60.0, -2e9), (40.0, 5e9)])
def test_width_rate_term_above_the_cell_size(Rd, Rdd, device):
    """R = 3 dx (sigma = 1.5 R): without the option rho (R^2 R'' + 2 R R'^2) / (sigma sqrt(pi)), with it
    rho (R^2 R'' + 1.5 R R'^2) / (sigma sqrt(pi)), both to 1e-14 relative of the larger term (float64 sums)."""
    R = 3 * DX
    off, sig = corrected(R, Rd, Rdd, False, device)
    on, sig_on = corrected(R, Rd, Rdd, True, device)
    assert sig == sig_on == pytest.approx(1.5 * R, rel=1e-14)
    k = RHO / (sig * math.sqrt(math.pi))
    scale = k * max(abs(R * R * Rdd), 2 * R * Rd * Rd)
    assert abs(off - k * (R * R * Rdd + 2 * R * Rd * Rd)) < 1e-14 * scale
    assert abs(on - k * (R * R * Rdd + 1.5 * R * Rd * Rd)) < 1e-14 * scale
    assert on < off  # the term always lowers the bubble's own field (R R'^2 > 0)


def test_width_rate_term_off_below_the_cell_size():
    """R = 0.6 dx: sigma = 1.5 dx stays fixed, the option changes nothing (bitwise)."""
    assert corrected(0.6 * DX, -60.0, -2e9, True) == corrected(0.6 * DX, -60.0, -2e9, False)


def test_width_rate_needs_3d():
    """The r-z ring correction has no width-rate term: the option is refused there by name."""
    with pytest.raises(ConfigError, match="self_correction_width_rate: needs a 3D grid"):
        cases.build("fig13_cavitating_jet", {"nuclei.self_correction_width_rate": True})  # r-z by default
