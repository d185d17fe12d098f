"""Nucleus <-> resolved gas conversion (gpucav/nuclei/conversion.py, issue 12) on tiny CPU grids.

Exact bookkeeping (a conversion moves gas mass, gas energy, gas volume and liquid mass between the nucleus and
the fluid to round-off: tolerances 1e-12 relative, float64 sums over a few thousand cells), the regimes the issue
lists (next to a wall, touching bubbles, an open side, leaving the domain, a cluster of high void fraction, a
non-finite state), and a cloud in which some nuclei convert and others stay that keeps its total gas mass in a
closed box.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.contracts import BlowUp
from gpucav.device import select
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  MaterialConfig, RegionState, TimeScheme)
from gpucav.materials import Eos
from gpucav.nuclei.options import ConversionConfig, NucleiConfig, Nucleus
from gpucav.simulation import build_simulation

DX = 2e-6
P0 = 1.0e6
SYM, FF, WALL = Boundary.SYMMETRY, Boundary.FAR_FIELD, Boundary.WALL


def make_sim(bubbles, n=10, sides=(SYM, FF, SYM, FF, SYM, FF), conversion=None, velocity=None, t_end=1e-7,
             device="cpu"):
    ax = AxisConfig(0.0, n * DX, n)
    b = BoundaryConfig(**dict(zip(("x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"), sides)),
                       far_field_origin=(0.0, 0.0, 0.0) if FF in sides else None)
    bg = RegionState(0, P0) if velocity is None else RegionState(0, P0, None, velocity)
    fluid = FluidConfig(geometry=Geometry.THREE_D, axes=(ax, ax, ax), thinc=True, time_scheme=TimeScheme.SSP_RK2,
                        materials=(MaterialConfig(name="water"), MaterialConfig(name="air", eos=Eos.IDEAL_GAS)),
                        boundaries=b, initial=InitialConfig(background=bg))
    nuclei = NucleiConfig(bubbles=tuple(Nucleus(position=p, R0=r, equilibrium_pressure=P0) for p, r in bubbles),
                          move=False, gravity=(0.0, 0.0, 0.0), include_vapor=False, include_surface_tension=False,
                          include_viscosity=False, conversion=conversion or ConversionConfig())
    case = Case(name="t", time=TimeConfig(t_end=t_end, cfl=0.3), output=OutputConfig(samples=2, checkpoints=0, plots=False),
                liquid=LiquidConfig(density=1000.0, sound_speed=1483.0, viscosity=0.0, surface_tension=0.0),
                driving=DrivingPressure(kind=DriveKind.CONSTANT, p0=P0), fluid=fluid, nuclei=nuclei).checked()
    sim = build_simulation(case, select(device))
    conv = sim.nuclei.conversion
    conv.bind(sim.fluid)
    return sim, conv


def set_rates(sim, Rd, Rdd=0.0):
    s = sim.nuclei.solver
    h = s.host_state()
    h["Rd"][: s.used], h["Rdd"][: s.used] = Rd, Rdd
    s.load_host_state(h)
    s.deposit()


def totals(sim):
    """(gas mass, gas energy, gas volume above the floor, liquid mass) of the fluid, each sum (1 - alpha_nuclei)
    x (density) x V: the fluid fills 1 - alpha_nuclei of a cell in the two-way source form."""
    fs = sim.fluid.solver
    q = fs.grid.interior(sim.fluid.state.q.numpy()).astype(np.float64)
    vol = fs.grid.cell_volumes() * (1.0 - sim.nuclei.solver.field.numpy()[0])
    return ((q[3] * vol).sum(), (q[5] * vol).sum(), ((q[1] - fs.cfg.alpha_min) * vol).sum(), (q[2] * vol).sum())


@pytest.fixture(scope="module")
def case_summary():
    """Summary of the nuclei_conversion case run to its end (~900 steps on 12^3, ~2.5 min on 2 CPU cores)."""
    from gpucav import cases  # noqa: PLC0415

    sim = build_simulation(cases.build("nuclei_conversion", {"output.samples": 20}, {}), select("cpu"))
    sim.advance()
    return {k: v[0] for k, v in sim.summary().items()}


@pytest.mark.slow
def test_case_nuclei_conversion_cycle(case_summary):
    """cases/nuclei_conversion.py: up (0.199 us), down (0.75 us) and up again as the nucleus rebounds past
    up_radius (at the 3D cfl 0.3; the cfl 0.4 runs, which carried an odd-even oscillation, stayed below it),
    gas mass to round-off at every conversion (1e-14), no pressure spike at the probe above 15 % of the driving
    amplitude (measured 3.3 % with the case's relaxation_energy 'relaxed_mass', 2.6 % with 'frozen'; 10 % at cfl 0.4
    with 'frozen': the cubic-fit residual over +-2 r/c, which also holds the
    collapse's own pressure wave at the down-conversion; far from conversions the same measure gives 1e-4),
    R_eq at the up-conversion within 6 % of the ODE (measured -0.25 %; 4.6 % at cfl 0.4: the nucleus' own
    error there, the conversion keeps R to round-off)."""
    s = case_summary
    assert s["conversions_up"] == 2 and s["conversions_down"] == 1
    assert s["gas_mass_error"] < 1e-14
    assert s["pressure_spike"] < 0.15
    assert abs(s["R_eq_error_at_up"]) < 0.06


@pytest.mark.xfail(strict=True, reason="issue 12's 5 % on R_eq across both conversions is not met on the CPU grid: the "
                   "resolved phase spans 1 .. 2.3 cells and lags the ODE into the collapse (see cases/nuclei_conversion.py); "
                   "R_eq_error_max 55 % with relaxation_energy 'relaxed_mass' (147 % with 'frozen', whose gas heating "
                   "is gone: docs/notes/relax-entropy.md), at the ODE's collapse minimum; the nucleus after the way "
                   "back 9.9 % off its restarted ODE (docs/notes/issue12-after-down.md); normalised by R_max still "
                   "13.5 %")
@pytest.mark.slow
def test_case_nuclei_conversion_within_five_percent(case_summary):
    assert case_summary["R_eq_error_max"] < 0.05


@pytest.mark.parametrize("device", ["cpu", pytest.param("cuda", marks=pytest.mark.gpu)])
def test_up_then_down_is_exact(device):
    """A growing nucleus (R = 1.5 dx, R' = 5 m/s) at the corner of an octant converts up and, at the same
    instant, back: the fluid gains share m gas mass, share p_g V / (gamma - 1) gas energy and share V gas volume
    to 1e-12, keeps its liquid mass to 1e-12; the nucleus comes back with R and p_g to 1e-10 and with the gas
    mass the fluid gives up to 1e-12.  That mass is m to 1e-6, not to round-off: the pocket's gas above the floor
    alpha_min leaves with the cell's mean gas density, and the floor gas (density 1 kg/m^3 here) mixed in."""
    R = 1.5 * DX
    sim, conv = make_sim([((0.0, 0.0, 0.0), R)], device=device)
    set_rates(sim, 5.0)
    t = sim.fluid.state.t
    before = totals(sim)
    m = conv.gas_mass_of(0)
    assert conv._convert_up(0, t, 0)
    mid = totals(sim)
    share, V = 0.125, 4.0 / 3.0 * math.pi * R**3
    assert abs((mid[0] - before[0]) / (share * m) - 1) < 1e-12
    assert abs((mid[1] - before[1]) / (share * P0 * V / 0.4) - 1) < 1e-12
    assert abs((mid[2] - before[2]) / (share * V) - 1) < 1e-12
    assert abs(mid[3] / before[3] - 1) < 1e-12
    assert int(sim.nuclei.solver.active.numpy()[0]) == 0 and len(conv.pockets) == 1
    pkt = conv.pockets[0]
    meas = conv._measure(pkt, t, 0)
    assert abs(meas["V"] / V - 1) < 1e-12 and abs(meas["m"] / m - 1) < 1e-6 and meas["share"] == share
    conv._convert_down(pkt, meas, 4 * math.pi * R * R * 5.0, 8 * math.pi * R * 25.0, t, 0)
    s = sim.nuclei.solver
    assert int(s.active.numpy()[0]) == 1 and not conv.pockets
    assert abs(s.R.numpy()[0] / R - 1) < 1e-10 and abs(conv.mass[0] / meas["m"] - 1) < 1e-14
    p_g = s.pg0.numpy()[0] * (s.R0.numpy()[0] / s.R.numpy()[0]) ** 4.2
    assert abs(p_g / P0 - 1) < 1e-6  # the floor gas' energy goes with the excess volume too (as for the mass)
    after = totals(sim)
    assert abs(after[0] + share * meas["m"] - mid[0]) < 1e-12 * m and abs(after[3] / before[3] - 1) < 1e-12
    assert [e["kind"] for e in conv.events] == ["up", "down"] and max(e["gas_mass_error"] for e in conv.events) < 1e-12


def test_next_to_a_wall_and_open_side():
    """A nucleus 1.05 R off a wall (x_lo, the corner of three walls): the whole sphere lands inside, gas volume
    V and mass m to 1e-12, liquid mass kept to 1e-12, and the near field carries the wall images (the bubble and 7 images).  A
    nucleus whose sphere would cross an open side stays a nucleus (conversions_blocked)."""
    R = 1.5 * DX
    c = (1.05 * R, 5 * DX, 5 * DX)
    sim, conv = make_sim([(c, R), ((9.5 * DX, 5 * DX, 1.5 * DX), 1.2 * DX)], sides=(WALL, FF, WALL, FF, WALL, FF))
    set_rates(sim, 5.0)
    before = totals(sim)
    assert conv._convert_up(0, 0.0, 0)
    assert not conv._convert_up(1, 0.0, 0) and conv.counts["blocked"] == 1
    after = totals(sim)
    V = 4.0 / 3.0 * math.pi * R**3
    assert abs((after[0] - before[0]) / conv.gas_mass_of(0) - 1) < 1e-12 and abs(after[3] / before[3] - 1) < 1e-12
    assert abs((after[2] - before[2]) / V - 1) < 1e-12
    from gpucav.nuclei import pockets as pk  # noqa: PLC0415
    g = conv.ginfo
    assert len(pk.image_centres(c, g.sides, g.lo, g.hi, conv._reach(R, conv._sigma(R, 5.0)[0]))) == 8


def test_touching_bubbles_merge():
    """Two growing nuclei 1.6 R apart convert in turn: the second sphere takes only the room the first left;
    the gas mass is 2 m to 1e-12, no gas fraction exceeds 1, and the next check finds one pocket (pockets_merged
    1).  The gas volume is 2 V within 5 % only: the first sphere filled the fluid's share of its cells while the
    second nucleus' Gaussian void still took part of them; when that void leaves, the fluid's share grows and
    the first gas spreads into it at a lower density (3.7 % here), which the relaxation then settles."""
    R = 1.5 * DX
    sim, conv = make_sim([((5 * DX, 5 * DX, 5 * DX), R), ((5 * DX + 1.6 * R, 5 * DX, 5 * DX), R)],
                         sides=(FF,) * 6)
    set_rates(sim, 5.0)
    before = totals(sim)
    assert conv._convert_up(0, 0.0, 0) and conv._convert_up(1, 0.0, 0)
    after = totals(sim)
    V = 4.0 / 3.0 * math.pi * R**3
    assert abs((after[2] - before[2]) / (2 * V) - 1) < 0.05
    assert abs((after[0] - before[0]) / (2 * conv.gas_mass_of(0)) - 1) < 1e-12
    assert sim.fluid.state.q.numpy()[1].max() <= 1.0 + 1e-12
    for k, p in enumerate(conv.pockets):
        p.hist = [(-2e-9, p.hist[0][1]), (-1e-9, p.hist[0][1])]
    conv._check_pockets(1e-9, 1)
    assert conv.counts["merged"] == 1 and len(conv.pockets) == 1


def test_high_void_fraction_cluster_converts():
    """A tight cluster of nuclei below the radius threshold whose sampled neighbourhood void fraction passes
    up_void_fraction (0.05 here) converts on that test, each into the room the others left."""
    R = 0.9 * DX
    pts = [((5 + i) * DX, (5 + j) * DX, 5 * DX) for i in (-0.5, 0.5) for j in (-0.5, 0.5)]
    sim, conv = make_sim([(p, R) for p in pts], sides=(FF,) * 6, conversion=ConversionConfig(up_void_fraction=0.05))
    set_rates(sim, 2.0)
    s = sim.nuclei.solver
    s.sample(sim.fluid.solver.w, 2)
    assert (s.a_s.numpy()[:4] > 0.05).all() and (s.R.numpy()[:4] < DX).all()
    before = totals(sim)
    for b in conv._flagged_slots():
        conv._convert_up(b, 0.0, 0)
    after = totals(sim)
    assert conv.counts["up"] == 4
    assert abs((after[0] - before[0]) / (4 * conv.gas_mass_of(0)) - 1) < 1e-12


def test_pocket_leaving_the_domain():
    """A pocket carried at 200 m/s through an open (extrapolation) side: it is never converted back while its gas
    touches the side, and its record is dropped once no gas above alpha_cut is left (pockets_left_domain 1)."""
    R = 1.2 * DX
    E = Boundary.EXTRAPOLATION
    sim, conv = make_sim([((8.0 * DX, 5 * DX, 5 * DX), R)], sides=(E,) * 6, velocity=(200.0, 0.0, 0.0), t_end=1e-7,
                         conversion=ConversionConfig(down_radius=0.2))
    set_rates(sim, 1.0)
    assert conv._convert_up(0, 0.0, 0)
    sim.fluid.solver.update_primitives(sim.fluid.state.q, 0.0)
    sim.advance(6e-8)
    assert conv.counts["left"] == 1 and conv.counts["down"] == 0 and not conv.pockets
    assert conv.gas_left > 0


def test_non_finite_state_raises():
    """A NaN in a tracked pocket's box raises BlowUp naming the pocket (never a silent NaN)."""
    sim, conv = make_sim([((0.0, 0.0, 0.0), 1.5 * DX)])
    set_rates(sim, 5.0)
    conv._convert_up(0, 0.0, 0)
    q = sim.fluid.state.q.numpy()
    h = sim.fluid.solver.grid.halos
    q[1, h[2], h[1], h[0]] = np.nan
    sim.fluid.state.q.assign(q)
    with pytest.raises(BlowUp, match="pocket of nucleus 0"):
        conv._check_pockets(0.0, 1)


def test_cloud_keeps_its_gas_mass():
    """Eight nuclei (R0 0.4 .. 1.4 dx, a jittered 2 x 2 x 2 lattice) growing at 2 m/s in a closed box (symmetry
    on every side): in the first step the three above 1 dx convert, the five others stay nuclei, and the total gas
    mass (nuclei + fluid, sum (1 - alpha_nuclei)(alpha rho)_gas V) is unchanged to 1e-13; over 11 more steps it
    drifts by the two-way source form's time discretisation only ((1 - alpha)(alpha rho) is conserved by the
    source theta = (d alpha/dt)/(1 - alpha) in the continuous limit, not per step: 2.3e-11 measured, bound 1e-9)."""
    radii = [0.4, 0.55, 0.7, 0.8, 0.9, 1.1, 1.25, 1.4]
    jitter = np.random.default_rng(3).uniform(-0.5, 0.5, (8, 3)) * DX
    pts = [np.array([i, j, k]) * DX + d for (i, j, k), d in zip(
        [(a, b, c) for a in (3.0, 9.0) for b in (3.0, 9.0) for c in (3.0, 9.0)], jitter)]
    sim, conv = make_sim([(tuple(p), r * DX) for p, r in zip(pts, radii)], n=12, sides=(SYM,) * 6)
    set_rates(sim, 2.0)
    m0 = conv.total_gas_mass()
    sim.advance(4.0e-10)  # one step (the CFL step is 5.3e-10 s)
    assert sim.step_count == 1 and conv.counts["up"] == 3
    assert int(sim.nuclei.solver.active.numpy()[: len(radii)].sum()) == 5
    assert abs(conv.total_gas_mass() / m0 - 1) < 1e-13
    sim.advance(12 * 4.0e-10)
    assert conv.counts["up"] == 3 and conv.counts["down"] == 0
    assert abs(conv.total_gas_mass() / m0 - 1) < 1e-9


def test_down_velocity_option_is_validated():
    """nuclei.conversion.down_velocity: 'region' (default) or 'shifted'; anything else is refused by name."""
    assert ConversionConfig().down_velocity == "region" and not ConversionConfig(down_velocity="shifted").problems()
    assert any("down_velocity: must be one of region, shifted, got 'sharp'" in p
               for p in ConversionConfig(down_velocity="sharp").problems())


@pytest.mark.parametrize("mode", ["region", "shifted"])
def test_down_velocity_inside_a_smeared_pocket(mode):
    """The way back's liquid velocity in the pocket's cells.  A pocket at the corner of an octant (R = 1.5 dx)
    collapses at R' = -20 m/s, but its cells move with half the homologous R' r / R only (a smeared mixture pocket
    of nuclei_conversion moved with 0.5 .. 0.7 of it, measured on 12^3).  'region': every cell of the pocket's
    region gets the pocket's mean velocity (0 at the corner) plus the nucleus' smoothed source flow, which points
    inward everywhere for a collapsing nucleus: equal to pockets.smoothed_field to 1e-12 m/s, and no cell moves
    outward.  'shifted' (the former rule) takes the whole homologous flow off the half one: the cells inside R
    then move outward (> +1 m/s here; +4.5 .. +6.8 m/s on 12^3 before, where the centre fell into tension)."""
    from gpucav.nuclei import pockets as pk  # noqa: PLC0415

    R, Rd = 1.5 * DX, -20.0
    sim, conv = make_sim([((0.0, 0.0, 0.0), R)], conversion=ConversionConfig(down_velocity=mode))
    set_rates(sim, 5.0)
    t = sim.fluid.state.t
    assert conv._convert_up(0, t, 0)
    pkt = conv.pockets[0]
    fs = sim.fluid.solver
    q = fs.grid.interior(sim.fluid.state.q.numpy()).astype(np.float64)
    geo = pk.BoxGeometry(pk.Box((0, 0, 0), (10, 10, 10)), (0.0, 0.0, 0.0), (DX,) * 3)
    r = np.linalg.norm(geo.x, axis=-1)
    rho = q[2:4].sum(axis=0)
    u_half = 0.5 * Rd * np.minimum(r / R, (R / np.maximum(r, 1e-30)) ** 2)  # half the sharp field, inside and out
    for d in range(3):
        q[6 + d] = rho * u_half * geo.x[..., d] / np.maximum(r, 1e-30)
    h = fs.grid.halos
    full = sim.fluid.state.q.numpy()
    full[:, h[2]:h[2] + 10, h[1]:h[1] + 10, h[0]:h[0] + 10] = q
    sim.fluid.state.q.assign(full)
    fs.update_primitives(sim.fluid.state.q, t)
    meas = conv._measure(pkt, t, 0)
    conv._convert_down(pkt, meas, 4 * math.pi * R * R * Rd, 8 * math.pi * R * Rd * Rd, t, 0)
    fs.update_primitives(sim.fluid.state.q, t)
    b = meas["box"]
    w = fs.grid.interior(fs.w.numpy()).astype(np.float64)[:, b.lo[2]:b.hi[2], b.lo[1]:b.hi[1], b.lo[0]:b.hi[0]]
    x = meas["geo"].x
    rr = np.linalg.norm(x, axis=-1)
    ur = (np.moveaxis(w[4:7], 0, -1) * x).sum(axis=-1) / rr
    reg = meas["region"]
    s = sim.nuclei.solver
    Rn, Rdn, Rddn = (float(getattr(s, k).numpy()[0]) for k in ("R", "Rd", "Rdd"))
    sig, sig_dot = conv._sigma(Rn, Rdn)
    images = pk.image_centres(np.zeros(3), conv.ginfo.sides, conv.ginfo.lo, conv.ginfo.hi, conv._reach(Rn, sig),
                              meas["onplane"])
    _, us = pk.radial_sum(meas["geo"], images, lambda r_: pk.smoothed_field(r_, Rn, Rdn, Rddn, sig, sig_dot, 1000.0))
    us_r = (us * x).sum(axis=-1) / rr
    if mode == "region":
        assert np.max(np.abs(ur[reg] - us_r[reg])) < 1e-12 and ur[reg].max() <= 0.0
    else:
        assert ur[reg & (rr < R)].max() > 1.0
