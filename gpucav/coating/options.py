"""Case section for the coating module (explicit MPM, gpucav/coating).

The coating is a layer of thickness ``thickness`` on a rigid substrate (or a
free-standing plate), modelled in 2D axisymmetric (r-z), plane strain (x-z)
or 3D (a quarter domain) by one material point code.  The top surface z = thickness is loaded by
a pressure: a synthetic pulse p(r, t) = P_m f(r/dr) g(t) for stand-alone runs,
or the fluid's wall-pressure map every fluid step.  With ``bottom = contact`` and
an ``initial_velocity`` towards z = 0 the block is instead a free body thrown at a
rigid wall (the Taylor impact test, cases/taylor_bar_copper.py).  All quantities SI.

``MaterialModel`` and ``Preset`` are defined in materials.py (the preset tables
are keyed by them) and re-exported here; ``check_case`` holds the checks that
need other sections of the Case.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..schema import in_range, positive
from .materials import MaterialModel, Preset, resolve


class Geometry(str, enum.Enum):
    """Kinematic model of the MPM domain."""

    AXISYMMETRIC = "axisymmetric"  # r-z, axis at r = 0 (hoop strain r/r0)
    PLANAR = "planar"  # plane strain x-y, symmetry plane at x = 0
    THREE_D = "3d"  # quarter domain, symmetry planes x = 0 and y = 0


class Bottom(str, enum.Enum):
    """What lies under the layer (z = 0)."""

    BONDED = "bonded"  # rigid substrate, perfectly bonded (v = 0)
    ABSORBING = "absorbing"  # free-standing plate continuing below: viscous dashpot
    FREE = "free"  # traction-free
    SLIP = "slip"  # rigid substrate, frictionless (v_z = 0)
    CONTACT = "contact"  # rigid wall, frictionless and one-sided: the body may press on it or leave it (impact)
    KELVIN = "kelvin"  # spring-dashpot (Kelvin-Voigt) bed: the substrate below, with static stiffness and radiation damping


class Side(str, enum.Enum):
    """Outer lateral boundary (r = width or x = width)."""

    ABSORBING = "absorbing"  # Lysmer-Kuhlemeyer dashpot: rho c_p v_n, rho c_s v_t
    FREE = "free"
    SLIP = "slip"  # v_n = 0 (symmetry plane): gives 1D uniaxial strain with a uniform load


class LoadSource(str, enum.Enum):
    SYNTHETIC = "synthetic"  # p(r, t) = P_m f(r / dr) g(t)
    FLUID = "fluid"  # the fluid module's wall-pressure map, each fluid step
    TABLE = "table"  # p(r, t) from an HDF5 table (gpucav/coating/table_load.py), every MPM sub-step


class Spatial(str, enum.Enum):
    """f(r/dr) of the synthetic pulse."""

    GAUSSIAN = "gaussian"  # exp(-(r/dr)^2)
    UNIFORM = "uniform"  # 1 for r < dr, 0 outside (dr >= width: the whole top)
    COSINE = "cosine"  # 0.5 (1 + cos(pi r/dr)) for r < dr, 0 outside


class Temporal(str, enum.Enum):
    """g(t) of the synthetic pulse (peak value 1)."""

    GAUSSIAN = "gaussian"  # exp(-((t - t_peak)/duration)^2)
    HALF_SINE = "half_sine"  # sin(pi t/duration) for 0 <= t <= duration
    TRIANGLE = "triangle"  # linear up to t_peak, linear down to zero at duration
    STEP = "step"  # 1 for t >= 0 (a smooth ramp over t_peak if t_peak > 0)


class Coupling(str, enum.Enum):
    ONE_WAY = "one_way"  # fluid sees a rigid wall
    TWO_WAY = "two_way"  # surface_velocity() is handed back to the fluid's wall


@dataclass(frozen=True)
class MaterialConfig:
    """Material model and constants; a constant left at None comes from the preset."""

    model: MaterialModel = MaterialModel.JOHNSON_COOK
    preset: Preset = Preset.POLYUREA
    density: float | None = None  # rho [kg/m^3]
    bulk_modulus: float | None = None  # K [Pa]
    shear_modulus: float | None = None  # G [Pa] (elastic, Johnson-Cook)
    g0: float | None = None  # instantaneous shear modulus G0 of eq. 30 [Pa]
    g_inf: float | None = None  # long-term shear modulus G_inf of eq. 30 [Pa]
    tau: float | None = None  # relaxation time of eq. 30 [s]
    jc_a: float | None = None  # Johnson-Cook A [Pa]
    jc_b: float | None = None  # Johnson-Cook B [Pa]
    jc_n: float | None = None  # Johnson-Cook n [-]
    jc_c: float | None = None  # Johnson-Cook C [-]
    jc_m: float | None = None  # Johnson-Cook m [-]
    t_ref: float | None = None  # reference temperature T_R [K]
    t_melt: float | None = None  # melting temperature T_m [K]
    ref_strain_rate: float = 1.0  # eps_dot_0 normalising the plastic strain rate [1/s] (paper: 1/s)
    rate_ratio_min: float = 1.0  # eps_dot*/eps_dot_0 is clamped to >= this (keeps 1 + C ln(.) >= 1) [-]
    specific_heat: float | None = None  # c [J/(kg K)] for adiabatic heating
    taylor_quinney: float = 0.9  # fraction of plastic work turned into heat [-]
    initial_temperature: float | None = None  # T0 [K] (default T_R)
    failure_plastic_strain: float | None = None  # particle detaches when eps_p >= this [-] (None: off)
    failure_strain: float | None = None  # ... or when the max principal log strain >= this [-] (None: off)

    def problems(self) -> list[str]:
        p: list[str] = []
        for name in ("density", "bulk_modulus", "shear_modulus", "g0", "g_inf", "tau", "specific_heat",
                     "t_melt", "failure_plastic_strain", "failure_strain"):
            v = getattr(self, name)
            if v is not None and not v > 0:
                p.append(f"{name}: must be > 0, got {v!r}")
        p += positive(self.ref_strain_rate, "ref_strain_rate", "1/s")
        p += in_range(self.taylor_quinney, "taylor_quinney", 0.0, 1.0)
        if p:
            return p
        try:
            m = resolve(self)
        except KeyError as e:
            return [f"preset: '{self.preset.value}' needs {e.args[0]} to be set for model '{self.model.value}'"]
        if self.model == MaterialModel.VISCOELASTIC and not m.g0 >= m.g_inf:
            p.append(f"g0: must be >= g_inf, got g0={m.g0}, g_inf={m.g_inf}")
        if self.model == MaterialModel.JOHNSON_COOK:
            if not m.t_melt > m.t_ref:
                p.append(f"t_melt: must be > t_ref, got {m.t_melt} <= {m.t_ref}")
            if m.jc_c > 0 and 1.0 + m.jc_c * math.log(self.rate_ratio_min) <= 0.0:
                lo = math.exp(-1.0 / m.jc_c)
                p.append(f"rate_ratio_min: 1 + C ln(ratio) must stay > 0; with C={m.jc_c} use >= {lo:.3g},"
                         f" got {self.rate_ratio_min}")
            if m.jc_a <= 0:
                p.append(f"jc_a: initial yield stress must be > 0 Pa, got {m.jc_a}")
        return p


@dataclass(frozen=True)
class LoadConfig:
    """Pressure on the top surface (acts along -z, normal to the deformed surface)."""

    source: LoadSource = LoadSource.SYNTHETIC
    amplitude: float = 100e6  # P_m [Pa]
    radius: float = 50e-6  # dr of f(r/dr) [m]
    spatial: Spatial = Spatial.GAUSSIAN
    temporal: Temporal = Temporal.HALF_SINE
    t_peak: float = 0.0  # peak time (gaussian, triangle) or ramp time (step) [s]
    duration: float = 1e-6  # half-sine/triangle duration, gaussian 1/e half-width [s]
    reference_pressure: float = 0.0  # subtracted from fluid or table wall pressures (the unstressed state) [Pa]
    table_path: str | None = None  # source = table: HDF5 file with t [s], r [m], p [Pa] (n_t, n_r)
    table_time_offset: float = 0.0  # source = table: the table is read at t + this [s]
    table_release: float | None = None  # source = table: after its last row, ramp the load to 0 over this [s] (None: hold)
    coupling: Coupling = Coupling.ONE_WAY  # with source = fluid: return surface velocity to the fluid

    def problems(self) -> list[str]:
        p = positive(self.radius, "radius", "m") + positive(self.duration, "duration", "s")
        if self.t_peak < 0:
            p.append(f"t_peak: must be >= 0 s, got {self.t_peak}")
        if self.table_release is not None and not (math.isfinite(self.table_release) and self.table_release > 0):
            p.append(f"table_release: must be > 0 s (or None: the last row holds), got {self.table_release!r}")
        if self.temporal == Temporal.TRIANGLE and not 0 < self.t_peak < self.duration:
            p.append(f"t_peak: must lie in (0, duration) for a triangle, got {self.t_peak}")
        p += self._table_problems()
        return p

    def _table_problems(self) -> list[str]:
        """source = table needs a readable table file (its contents are checked when it is loaded)."""
        if self.source != LoadSource.TABLE:
            return []
        if not self.table_path:
            return ["table_path: source 'table' needs an HDF5 file with datasets t, r, p"]
        if not Path(self.table_path).is_file():
            return [f"table_path: no such file {self.table_path!r}"]
        return []


@dataclass(frozen=True)
class CoatingConfig:
    """Explicit MPM coating layer (APIC transfers, quadratic B-splines, F-bar).

    ``width`` is the radius (axisymmetric), the half-width (planar) or the side
    of the quarter domain (3d) of the material block.
    """

    geometry: Geometry = Geometry.AXISYMMETRIC
    thickness: float = 100e-6  # layer thickness h [m]
    width: float = 500e-6  # radius (axisymmetric) or half-width (planar) of the MPM domain [m]
    cells_across: int = 20  # grid cells across the thickness (dx = thickness / cells_across) [-]
    particles_per_cell: int = 2  # particles per cell per direction [-]
    headroom: float = 0.5  # free grid above and beside the layer, as a fraction of thickness (bulging) [-]
    bottom: Bottom = Bottom.BONDED
    side: Side = Side.ABSORBING
    cfl: float = 0.3  # MPM sub-step: dt = cfl dx / (c_p + |v|_max) [-]
    fbar: bool = True  # smooth J through the grid (F-bar) to avoid volumetric locking
    # F-bar volume blend theta: the pressure uses ln J_used = (1 - theta) ln J_bar + theta ln J, which gives the
    # particle's own J a stiffness theta K and damps F-bar's checkerboard null mode (fig32 at 2.5 um cells);
    # 0 = plain F-bar (default, bitwise the old scheme), 1 = no smoothing; needs fbar = true [-]
    fbar_blend: float = 0.0
    initial_velocity: tuple[float, float] = (0.0, 0.0)  # (v_x, v_z) of every particle at t = 0 (3D: v_y = 0) [m/s]
    wall_friction: float = 0.0  # Coulomb friction coefficient of the 'contact' wall [-]
    # bottom = 'kelvin': traction -(k u + c v) per unit area on the bottom face, normal (z) values below; the
    # tangential ones follow from the same substrate (solver.kelvin_support).  None: from the layer's own
    # material as the half-space below: k = 4 G / (pi (1 - nu) a) (rigid disc of radius a on a half-space),
    # c = rho c_p (Lysmer-Kuhlemeyer), a = width (3d: the quarter's 2 width x 2 width footprint as a disc)
    support_stiffness: float | None = None  # normal spring per unit area k_n [Pa/m]
    support_damping: float | None = None  # normal dashpot per unit area c_n [Pa s/m]
    material: MaterialConfig = field(default_factory=MaterialConfig)
    load: LoadConfig = field(default_factory=LoadConfig)

    def problems(self) -> list[str]:
        p: list[str] = []
        p += positive(self.thickness, "thickness", "m") + positive(self.width, "width", "m")
        p += in_range(self.cells_across, "cells_across", 2, 4096)
        p += in_range(self.particles_per_cell, "particles_per_cell", 1, 4)
        p += in_range(self.cfl, "cfl", 1e-3, 0.9) + in_range(self.headroom, "headroom", 0.0, 10.0)
        v0 = tuple(self.initial_velocity)
        if len(v0) != 2 or not all(isinstance(c, (int, float)) and math.isfinite(c) for c in v0):
            p.append(f"initial_velocity: must be two finite numbers (v_x, v_z) in m/s, got {self.initial_velocity!r}")
        elif self.geometry == Geometry.AXISYMMETRIC and v0[0] != 0.0:
            p.append(f"initial_velocity: v_x must be 0 in the axisymmetric model (radial motion of the axis),"
                     f" got {v0[0]}")
        elif self.geometry == Geometry.THREE_D and v0[0] != 0.0:
            p.append(f"initial_velocity: v_x must be 0 in the 3d model (x = 0 and y = 0 are symmetry planes),"
                     f" got {v0[0]}")
        p += in_range(self.wall_friction, "wall_friction", 0.0, 10.0)
        fb = self.fbar_blend
        if isinstance(fb, bool) or not isinstance(fb, (int, float)) or not (math.isfinite(fb) and 0.0 <= fb <= 1.0):
            p.append(f"fbar_blend: must be a number in [0, 1] (fraction of the particle's own ln J in the pressure),"
                     f" got {fb!r}")
        elif fb > 0 and not self.fbar:
            p.append(f"fbar_blend: blends F-bar's J_bar with the particle J, so it needs fbar = true, got fbar_blend ="
                     f" {fb} with fbar = false")
        if self.wall_friction > 0 and self.bottom != Bottom.CONTACT:
            p.append(f"wall_friction: only the 'contact' bottom has friction, got bottom = '{self.bottom.value}'")
        for name, unit in (("support_stiffness", "Pa/m"), ("support_damping", "Pa s/m")):
            v = getattr(self, name)
            if v is None:
                continue
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                p.append(f"{name}: must be a finite number >= 0 {unit}, got {v!r}")
            elif self.bottom != Bottom.KELVIN:
                p.append(f"{name}: only the 'kelvin' bottom has a support, got bottom = '{self.bottom.value}'")
        if self.thickness > 0 and self.width > 0 and self.cells_across >= 2:
            dx = self.thickness / self.cells_across
            nx = math.ceil(self.width / dx)
            if nx > 16384:
                p.append(f"width: {nx} cells across the width (dx = {dx:.3g} m); reduce width or cells_across")
        return p


def check_case(case) -> list[str]:
    """Cross-section checks of the coating against the rest of the Case (duck-typed on ``case``).

    Reads ``case.coating`` and ``case.fluid`` only; called by ``Case.validate``
    once every section is valid on its own.
    """
    c = case.coating
    if c is None:
        return []
    p: list[str] = []
    if c.load.source == LoadSource.FLUID and case.fluid is None:
        p.append("coating.load.source: 'fluid' needs a fluid section (or use 'synthetic')")
    if c.load.coupling == Coupling.TWO_WAY and c.load.source != LoadSource.FLUID:
        p.append("coating.load.coupling: 'two_way' needs load.source = 'fluid'")
    if c.load.source == LoadSource.TABLE and c.geometry == Geometry.THREE_D:
        p.append("coating.load.source: 'table' is implemented for the 2D models (axisymmetric, planar) only")
    return p


__all__ = ["check_case", "CoatingConfig", "MaterialConfig", "LoadConfig", "Geometry", "MaterialModel", "Preset",
           "Bottom", "Side", "LoadSource", "Spatial", "Temporal", "Coupling"]
