"""Low-frequency sound speed of a bubbly layer of two-way nuclei (cases/nuclei_sound_speed.py) vs the linear theory."""
from __future__ import annotations

import pytest

from gpucav import cases
from gpucav.device import select
from gpucav.simulation import build_simulation


@pytest.mark.parametrize("void_fraction", ["1e-3", "1e-2"])
def test_bubbly_layer_sound_speed_matches_low_frequency_theory(void_fraction):
    # A 10 us sin^2 pulse through R0 = 10 um nuclei on a lattice; speed from the time centroids of the pulse at two
    # probes one pulse length apart (the omega -> 0 group delay) against the omega -> 0 linear theory with the
    # model's own gas law: K = k p_g0 - 2 sigma / (3 R0).  The bound, 2 %; observed +0.13 % (1e-3) and
    # -1.3 % (1e-2) at 20 cells per pulse (at tau = 20 us: +1.2 % and -0.2 %: the scatter is the resolution's).
    # Plain Wood (K = k p0) is 4 % slower than the reference: the measurement must sit nearer the reference.
    case = cases.build("nuclei_sound_speed", {}, {"void_fraction": void_fraction, "tau": "10e-6"})
    sim = build_simulation(case, select("cpu"))
    sim.advance()
    s = {k: v[0] for k, v in sim.summary().items()}
    assert abs(s["void_fraction"] - float(void_fraction)) < 0.005 * float(void_fraction)
    assert abs(s["sound_speed"] - s["reference_speed"]) < 0.02 * s["reference_speed"]
    assert abs(s["sound_speed"] - s["wood_speed"]) > 2 * abs(s["sound_speed"] - s["reference_speed"])
    assert s["wood_speed"] < 0.97 * s["reference_speed"]
    assert s["nuclei_cap_hits"] == 0
