"""3D MPM coating (quarter domain): plane P wave against c_p, a Johnson-Cook pit smoke run, and an
elastic bar thrown at the contact wall against the r-z model (the same kernels, one dimension up)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from gpucav.coating.options import (Bottom, CoatingConfig, Geometry, LoadConfig, MaterialConfig, MaterialModel,
                                    Preset, Side, Spatial, Temporal)
from gpucav.config import Case, OutputConfig, TimeConfig


def test_3d_p_wave_and_absorbing_bottom(cpu_device):
    """Uniform Gaussian pulse down a 3D column (slip sides: uniaxial strain), 20 cells.

    Speed from velocity-peak times at L/4 and 3L/4: within 3% of c_p (measured
    -1.5%: the pulse half-width is only 6.7 cells here, and the 2D solver shows
    the same -1.5% at this resolution, falling to 0.06% at 13 cells).  Peak
    velocity P/(rho c_p) within 3%; reflected energy from the absorbing bottom < 5%
    (measured 0.1%).
    """
    from gpucav.coating.solver import CoatingMPM

    rho, g, L, cells = 1000.0, 0.5e9, 1e-3, 20
    cp = math.sqrt((2 * g + 4 * g / 3) / rho)
    w = L / cp / 3
    cfg = CoatingConfig(geometry=Geometry.THREE_D, thickness=L, width=2 * L / cells, cells_across=cells,
                        side=Side.SLIP, bottom=Bottom.ABSORBING,
                        material=MaterialConfig(model=MaterialModel.ELASTIC, preset=Preset.CUSTOM, density=rho,
                                                bulk_modulus=2 * g, shear_modulus=g),
                        load=LoadConfig(amplitude=1e6, radius=1.0, spatial=Spatial.UNIFORM,
                                        temporal=Temporal.GAUSSIAN, t_peak=3 * w, duration=w))
    s = CoatingMPM(cfg, cpu_device)
    x0 = s.x0.to_numpy()
    col = np.flatnonzero((x0[:, 0] == x0[:, 0].min()) & (x0[:, 1] == x0[:, 1].min()))
    probes = [col[np.argmin(np.abs(x0[col, 2] - (L - d)))] for d in (0.25 * L, 0.75 * L)]
    depth = L - x0[probes, 2]
    dt, t = s.stable_dt(), 0.0
    ts, vz, energy = [], [], []
    while t < 7 * w + 1.5 * L / cp:
        s.substep(dt, s.synthetic_scale(t))
        t += dt
        ts.append(t)
        vz.append(-s.v.to_numpy()[probes, 2])
        if len(ts) % 5 == 0:
            energy.append(sum(s.energies()))
    ts, vz = np.array(ts), np.array(vz)

    def peak(v):
        k = int(np.argmax(v))
        a, b, c = v[k - 1], v[k], v[k + 1]
        return ts[k] + 0.5 * (a - c) / (a - 2 * b + c) * dt, b

    (t1, a1), (t2, _) = peak(vz[:, 0]), peak(vz[:, 1])
    assert abs((depth[1] - depth[0]) / (t2 - t1) / cp - 1) < 0.03
    assert abs(a1 * rho * cp / 1e6 - 1) < 0.03
    assert energy[-1] / max(energy) < 0.05


def test_3d_johnson_cook_pit_through_adapter(cpu_device):
    """A 3D polyurea layer under a 100 MPa pulse dents, yields and writes 3D VTK points."""
    from gpucav.coating.adapter import make_module

    cfg = CoatingConfig(geometry=Geometry.THREE_D, thickness=40e-6, width=60e-6, cells_across=4,
                        material=MaterialConfig(model=MaterialModel.JOHNSON_COOK, preset=Preset.POLYUREA),
                        load=LoadConfig(amplitude=100e6, radius=30e-6, temporal=Temporal.HALF_SINE, duration=0.2e-6))
    case = Case(name="t3", time=TimeConfig(t_end=1e-7), output=OutputConfig(samples=2, checkpoints=0), coating=cfg)
    assert case.validate() == []
    mod = make_module(case, cpu_device)
    mod.step(0.0, 1e-7)
    s = mod.sample(1e-7)
    assert s["pit_depth"] > 0 and s["max_plastic_strain"] > 0
    assert np.isfinite(s["max_von_mises"])
    ds = mod.vtk_datasets(1e-7)["coating"]
    assert ds.n_points == mod.mpm.n and np.ptp(ds.points[:, 1]) > 0


def test_3d_wall_map_matches_synthetic_and_returns_velocity_map(cpu_device):
    """A uniform 3D WallLoad map over the full wall (all four quadrants) acts exactly like
    the uniform synthetic load; surface_velocity() comes back on the map's (x, y) grid."""
    from gpucav.coating.adapter import make_module
    from gpucav.coating.options import Coupling, LoadSource
    from gpucav.contracts import WallLoad

    def case(source, coupling=Coupling.ONE_WAY):
        cfg = CoatingConfig(geometry=Geometry.THREE_D, thickness=40e-6, width=40e-6, cells_across=4,
                            material=MaterialConfig(model=MaterialModel.ELASTIC, preset=Preset.POLYUREA),
                            load=LoadConfig(source=source, coupling=coupling, amplitude=1e6, radius=1.0,
                                            spatial=Spatial.UNIFORM, temporal=Temporal.STEP))
        return Case(name="m3", time=TimeConfig(t_end=1e-7), output=OutputConfig(samples=2, checkpoints=0),
                    coating=cfg)

    syn = make_module(case(LoadSource.SYNTHETIC), cpu_device)
    cpl = make_module(case(LoadSource.FLUID, Coupling.TWO_WAY), cpu_device)
    x, y = np.linspace(-1e-4, 1e-4, 21), np.linspace(-1e-4, 1e-4, 17)
    load = WallLoad(coords=(x, y), pressure=np.full((21, 17), 1e6), geometry="3d")
    for k in range(3):
        cpl.apply_wall_pressure(load)
        cpl.step(k * 2e-8, 2e-8)
        syn.step(k * 2e-8, 2e-8)
    assert np.allclose(cpl.mpm.x.to_numpy(), syn.mpm.x.to_numpy(), rtol=0, atol=1e-15)
    vel = cpl.surface_velocity()
    assert vel.shape == (21, 17) and np.all(vel < 0)


@pytest.mark.slow
def test_3d_quarter_domain_matches_axisymmetric(cpu_device):
    """Elastic polyurea layer (60 um, 6 cells) under a 1 MPa Gaussian half-sine pulse:
    the 3D quarter domain and the r-z model must give the same centre deflection.
    Tolerance 3% on the peak (measured 1.4%: the outer boundary is a square in 3D
    and a circle in r-z, and 6 cells resolve the splines coarsely)."""
    from gpucav.coating.adapter import make_module

    peaks = []
    for geometry in (Geometry.AXISYMMETRIC, Geometry.THREE_D):
        cfg = CoatingConfig(geometry=geometry, thickness=60e-6, width=100e-6, cells_across=6,
                            material=MaterialConfig(model=MaterialModel.ELASTIC, preset=Preset.POLYUREA),
                            load=LoadConfig(amplitude=1e6, radius=50e-6, temporal=Temporal.HALF_SINE,
                                            duration=0.5e-6))
        mod = make_module(Case(name="x", time=TimeConfig(t_end=4e-7), coating=cfg), cpu_device)
        pit = []
        for k in range(16):
            mod.step(k * 2.5e-8, 2.5e-8)
            pit.append(mod.mpm.pit_depth())
        peaks.append(max(pit))
    assert peaks[0] > 1e-7
    assert abs(peaks[1] / peaks[0] - 1) < 0.03


def _bar_rebound(cpu_device, geometry):
    """Mean axial velocity of an elastic copper bar (L = 4 mm, half-width 0.4 mm, 40 cells
    along it) thrown at 10 m/s onto the frictionless one-sided 'contact' wall, sampled at
    60 instants over 3 L/c0; returns (zero-crossing time / (L/c0), rebound speed / V0)."""
    from gpucav.coating.solver import CoatingMPM

    L, R, V0 = 4e-3, 0.4e-3, 10.0
    cfg = CoatingConfig(geometry=geometry, thickness=L, width=R, cells_across=40, headroom=0.1,
                        bottom=Bottom.CONTACT, side=Side.FREE, initial_velocity=(0.0, -V0),
                        material=MaterialConfig(model=MaterialModel.ELASTIC, preset=Preset.COPPER),
                        load=LoadConfig(amplitude=0.0))
    mpm = CoatingMPM(cfg, cpu_device)
    m = mpm.mat
    c0 = math.sqrt(9 * m.bulk_modulus * m.shear_modulus / (3 * m.bulk_modulus + m.shear_modulus) / m.density)
    t_wave = L / c0
    times = np.linspace(0.0, 3.0 * t_wave, 61)
    vmean = []
    for a, b in zip(times[:-1], times[1:]):
        mpm.advance(a, b - a)
        v = mpm.v.to_numpy()[:, -1]
        vmean.append(float(np.sum(mpm.mass_np * v) / np.sum(mpm.mass_np)))
    vmean, t = np.array(vmean), times[1:]
    k = int(np.argmax(vmean > 0.0))
    t_cross = t[k - 1] + (t[k] - t[k - 1]) * (-vmean[k - 1]) / (vmean[k] - vmean[k - 1])
    return t_cross / t_wave, float(np.mean(vmean[t > 2.5 * t_wave])) / V0


def test_3d_contact_wall_and_initial_velocity_match_axisymmetric(cpu_device):
    """The contact wall and the initial velocity in 3D (a square bar, quarter domain) against
    the r-z model of a round bar of the same half-width, both against 1D wave theory: the
    mean velocity crosses zero at L/c0 and the bar leaves at +V0.  Tolerances: crossing
    within 10% of L/c0 and rebound 0.85-1.0 V0 for both (L/D = 5 and 4 cells across the
    half-width: lateral inertia delays and dissipates a little; node clipping may only
    remove energy), and 3D within 3% of r-z in both (same kernels, one dimension up: the
    square and round sections differ only in their lateral modes).  Measured: r-z 1.002 / 0.934,
    3D 1.006 / 0.927 (0.4% and 0.7% apart).  Options: a 3D contact case validates; v_x != 0 is refused in 3D."""
    ok = CoatingConfig(geometry=Geometry.THREE_D, bottom=Bottom.CONTACT, initial_velocity=(0.0, -5.0),
                       load=LoadConfig(amplitude=0.0))
    assert Case(name="c3", time=TimeConfig(t_end=1e-6), coating=ok).validate() == []
    bad = Case(name="c3", time=TimeConfig(t_end=1e-6),
               coating=CoatingConfig(geometry=Geometry.THREE_D, initial_velocity=(1.0, 0.0))).validate()
    assert any(m.startswith("coating.initial_velocity:") and "v_x must be 0" in m for m in bad)
    cross2, reb2 = _bar_rebound(cpu_device, Geometry.AXISYMMETRIC)
    cross3, reb3 = _bar_rebound(cpu_device, Geometry.THREE_D)
    for cross, reb in ((cross2, reb2), (cross3, reb3)):
        assert abs(cross - 1.0) < 0.10, (cross2, cross3)
        assert 0.85 < reb <= 1.0, (reb2, reb3)
    assert abs(cross3 / cross2 - 1.0) < 0.03 and abs(reb3 / reb2 - 1.0) < 0.03, (cross2, cross3, reb2, reb3)
