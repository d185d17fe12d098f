"""The bubble-particle recipe (cases/_bubble_particle.py: fig21 / fig23 / fig26) lets its bubble grow and
collapse: the far field is the radiation condition about the wall point, not the plane condition.

Up to 962dced the recipe's far-field sides used the plane characteristic condition 30-40 um from the bubble;
it read the liquid's incompressible outflow as an outgoing wave (p - p_inf ~ rho c u) and the bubble crept to
its equilibrium radius with no maximum (10 -> 16.2 um at 6 us on the CPU at 4 um cells, 10 -> 16.9 um in
12 us on an H100 at 0.8 um).  Measurements behind the bounds: /work/notes/bpfar.md (bpfar, session 12).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gpucav import cases
from gpucav.device import select
from gpucav.simulation import build_simulation


def test_recipe_far_field_is_the_radiation_condition_about_the_wall_point():
    for name, params in (("fig21_particle_d5", {}), ("fig23_particle_d20", {}), ("fig26_standoff", {}),
                         ("fig26_standoff", {"standoff": "25e-6"})):
        case = cases.build(name, {}, params)
        b, axes = case.fluid.boundaries, case.fluid.axes
        assert b.far_field_origin == (0.0, 0.0, 0.0), name
        assert (b.x_lo, b.x_hi, b.y_hi, b.z_hi) == ("far_field",) * 4 and b.z_lo == "wall", name
        # margins: bubble centre (x = 0, y = 0, z = standoff) at least 60 um from x_lo / y_hi, 52.5 um below the top
        standoff = case.fluid.initial.bubbles[0].center[2]
        assert axes[0].lo <= -60e-6 * (1 - 1e-12) and axes[1].hi >= 60e-6 * (1 - 1e-12), name
        assert axes[2].hi - standoff >= 52.5e-6 * (1 - 1e-12), name


@pytest.mark.slow
def test_fig21_bubble_reaches_a_maximum_and_turns():
    """fig21 without its particle (the particle leaves R_eq unchanged to 0.05 %: 21.64 vs 21.65 um at 4 um
    cells) at 4 um cells to 4.5 us (~6k steps, a few minutes on 2 cores).

    Measured at this set-up (bpfar, with a Keller-Herring bubble added, 6k steps): R_max 22.8 um at 3.10 us,
    R(4.5 us) 21.2 um; the 40 um box of 962dced gave 21.7 um at 2.96 us, an 80 um box 23.3 um at 3.23 us.
    The plane condition gave R rising monotonically to t_end (16.2 um at 6 us), so the first two checks
    separate the two: an interior maximum (at least 0.5 us before t_end) and R(t_end) at least 2 % below it.
    R_max within 15 % of the free Keller-Herring 26.0 um: not a tuned bound but the coarse grid's known
    loss (4 um cells are 2.5 per R0; 2.5 um cells gave 23.2 um against 21.7 um at 4 um in the 40 um box).
    t(R_max) between the free bubble's 2.84 us less 10 % and the wall-image Rayleigh-Plesset's 3.42 us
    plus 10 % (the wall slows the growth; the image model is first order in R / 2 standoff)."""
    case = cases.build("fig21_particle_d5", {"time.t_end": "4.5e-6", "output.samples": "90",
                                             "output.checkpoints": "0", "output.plots": "false"}, {"cell": "4e-6"})
    case = replace(case, particles=None)
    sim = build_simulation(case, select("cpu"))
    sim.advance()
    s = sim.series_arrays()
    t, R = s["t"], s["fluid_R_eq"]
    i = int(np.argmax(R))
    assert t[i] < t[-1] - 0.5e-6, (t[i], R[i])
    assert R[-1] < 0.98 * R[i], (R[-1], R[i])
    assert abs(R[i] / 26.0e-6 - 1.0) < 0.15, R[i]
    assert 0.9 * 2.84e-6 < t[i] < 1.1 * 3.42e-6, t[i]
