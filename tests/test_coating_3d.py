"""3D MPM coating (quarter domain): plane P wave against c_p and a Johnson-Cook pit smoke run."""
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
    from gpucav.coating.solver3d import CoatingMPM3D

    rho, g, L, cells = 1000.0, 0.5e9, 1e-3, 20
    cp = math.sqrt((2 * g + 4 * g / 3) / rho)
    w = L / cp / 3
    cfg = CoatingConfig(geometry=Geometry.THREE_D, thickness=L, width=2 * L / cells, cells_across=cells,
                        side=Side.SLIP, bottom=Bottom.ABSORBING,
                        material=MaterialConfig(model=MaterialModel.ELASTIC, preset=Preset.CUSTOM, density=rho,
                                                bulk_modulus=2 * g, shear_modulus=g),
                        load=LoadConfig(amplitude=1e6, radius=1.0, spatial=Spatial.UNIFORM,
                                        temporal=Temporal.GAUSSIAN, t_peak=3 * w, duration=w))
    s = CoatingMPM3D(cfg, cpu_device)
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
