"""Two-way nuclei through the fluid's source hook: the Fig. 2 bubble as one nucleus vs the Keller-Herring ODE."""
from __future__ import annotations

import pytest

from gpucav import cases
from gpucav.device import select
from gpucav.simulation import build_simulation


def _run(**sets):
    case = cases.build("nuclei_single_bubble", {k: str(v) for k, v in sets.items()}, {"dx_over_Rmax": "4"})
    sim = build_simulation(case, select("cpu"))
    sim.advance()
    return {k: v[0] for k, v in sim.summary().items()}


def test_single_two_way_nucleus_matches_ode():
    # dx = 4 R_max, sigma = 1.5 dx, self-correction on: the bounds (R_max and the time of the first
    # minimum within 3 %, R_min within 5 % of the ODE); observed -0.8 %, -0.4 %, +2.6 %.  Without the
    # correction the bubble drives itself: t_min is 3 % late (7x the corrected error).  The source form
    # loses liquid mass at O(alpha): below 1e-4 here (observed 5e-6).
    s = _run(**{"nuclei.kernel_width": 1.5})
    assert abs(s["R_max_error"]) < 0.03
    assert abs(s["t_min_error"]) < 0.03
    assert abs(s["R_min_error"]) < 0.05
    assert s["liquid_mass_error"] < 1e-4
    off = _run(**{"nuclei.kernel_width": 1.5, "nuclei.self_correction": "false"})
    assert abs(off["t_min_error"]) > 3 * abs(s["t_min_error"])


@pytest.mark.gpu
def test_single_nucleus_on_cuda_matches_ode_and_repeats_bitwise():
    # The CI point on CUDA: same bounds as on the CPU, and two runs give bitwise-equal radius histories
    # (fixed-order deposit, no float atomics).
    import warp as wp

    if not wp.is_cuda_available():
        pytest.skip("no CUDA device")
    case = cases.build("nuclei_single_bubble", {}, {"dx_over_Rmax": "4"})
    runs = []
    for _ in range(2):
        sim = build_simulation(case, select("cuda"))
        sim.advance()
        runs.append(({k: v[0] for k, v in sim.summary().items()}, sim.nuclei.solver.field.numpy()))
    s = runs[0][0]
    assert abs(s["R_max_error"]) < 0.03 and abs(s["t_min_error"]) < 0.03 and abs(s["R_min_error"]) < 0.05
    assert runs[0][0]["nuclei_R_min"] == runs[1][0]["nuclei_R_min"]
    assert (runs[0][1] == runs[1][1]).all()
