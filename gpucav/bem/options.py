"""Case section for the boundary-element bubble (owned by gpucav/bem).

The BEM bubble is a potential-flow bubble near an (optional) rigid wall at
z = 0, the liquid filling z > 0.  The bubble starts as a sphere of radius R0
centred on the z axis at height ``standoff`` (None: no wall, free field).
The far-field pressure p_inf(t) is the Case's ``driving`` section.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field

from ..schema import in_range, positive


class BemGeometry(str, enum.Enum):
    """Discretisation of the bubble surface."""

    AXISYMMETRIC = "axisymmetric"  # meridian curve of nodes, ring kernels (fast)
    THREE_D = "3d"  # triangular panels (gpucav/bem/panel3d.py)


@dataclass(frozen=True)
class ShearFlowConfig:
    """Background boundary-layer flow V_bas = f(z) e_x (paper eq. 7-10, 34); needs the 3D geometry."""

    edge_velocity: float = 0.0  # Blasius edge (outer) velocity U_e [m/s]; 0 switches shear off
    thickness: float = 200e-6  # boundary-layer thickness delta_99 where f = 0.99 U_e [m]

    def problems(self) -> list[str]:
        p: list[str] = []
        if self.edge_velocity < 0:
            p.append(f"edge_velocity: must be >= 0 m/s, got {self.edge_velocity!r}")
        return p + positive(self.thickness, "thickness", "m")


@dataclass(frozen=True)
class BemConfig:
    """Boundary-element bubble near a rigid wall (paper sections 2.1, 3.1)."""

    geometry: BemGeometry = BemGeometry.AXISYMMETRIC
    R0: float = 10e-6  # initial (spherical) radius [m]
    standoff: float | None = 25e-6  # distance from the initial bubble centre to the wall [m]; None: no wall
    Rdot0: float = 0.0  # initial uniform radial wall velocity [m/s]
    equilibrium_pressure: float | None = 1.0e6  # liquid pressure the nucleus balances at R0 [Pa]; sets p_gas0
    p_gas0: float | None = None  # gas pressure at R0 [Pa]; used when equilibrium_pressure is None (0: empty cavity)
    polytropic_k: float = 1.4  # polytropic exponent of eq. 6 [-]
    include_vapor: bool = True  # vapour at the liquid's vapour pressure inside the bubble
    include_surface_tension: bool = True  # sigma * curvature in the surface pressure (eq. 5)
    node_count: int = 65  # nodes on the meridian curve, axis to axis (axisymmetric) [-]
    quad_points: int = 6  # Gauss points per element for regular integrals [-]
    mesh_frequency: int = 6  # 3D only: icosphere frequency, 10 f^2 + 2 nodes (6: 362 nodes, 720 panels) [-]
    phi_step: float = 0.03  # max change of potential per step / (R_eq * U_ref) (adaptive dt) [-]
    move_step: float = 0.15  # max node displacement per step / smallest element length [-]
    dt_min: float = 1e-14  # smallest allowed step; below it the run stops as a blow-up [s]
    smooth_every: int = 5  # apply 5-point smoothing every N steps (0: never) [-]
    regrid_every: int = 5  # redistribute nodes (arclength + curvature weight) every N steps (0: never) [-]
    regrid_curvature_weight: float = 0.0  # node density ~ 1 + w * |curvature| * R_eq (0: equal arclength) [-]
    jet_threshold: float = 0.02  # re-entrant jet exists when the axis dips this fraction of R_eq below the rim [-]
    handoff_fraction: float = 0.05  # hand-off when jet tip to far side gap < this fraction of R_max [-]
    stop_at_handoff: bool = True  # freeze the BEM at hand-off (else run on to jet impact)
    handoff_to_fluid: bool = False  # at hand-off, start the compressible solver (case.fluid) from the BEM state
    impact_fraction: float = 0.005  # jet impact when the axial gap < this fraction of R_max [-]
    wall_probe_radii: tuple[float, ...] = (0.0,)  # radial positions of wall-pressure probes on z = 0 [m]
    contour_every: int = 100  # bubble contour kept for the Fig. 3 plot every N steps [-]
    shear: ShearFlowConfig = field(default_factory=ShearFlowConfig)

    def problems(self) -> list[str]:
        p = positive(self.R0, "R0", "m")
        if self.standoff is not None and self.R0 > 0 and not self.standoff > self.R0:
            p.append(f"standoff: the bubble must start clear of the wall (standoff > R0 = {self.R0:g} m), "
                     f"got {self.standoff!r}; use None for no wall")
        if self.equilibrium_pressure is None and self.p_gas0 is None:
            p.append("p_gas0: set either equilibrium_pressure or p_gas0")
        if self.p_gas0 is not None and self.p_gas0 < 0:
            p.append(f"p_gas0: must be >= 0 Pa, got {self.p_gas0!r}")
        p += in_range(self.polytropic_k, "polytropic_k", 1.0, 5.0 / 3.0)
        p += in_range(self.node_count, "node_count", 9, 801)
        p += in_range(self.quad_points, "quad_points", 2, 16)
        p += in_range(self.mesh_frequency, "mesh_frequency", 2, 16)
        p += in_range(self.phi_step, "phi_step", 1e-5, 0.5)
        p += in_range(self.move_step, "move_step", 1e-4, 0.5)
        p += positive(self.dt_min, "dt_min", "s")
        p += in_range(self.smooth_every, "smooth_every", 0, 10_000)
        p += in_range(self.regrid_every, "regrid_every", 0, 10_000)
        p += in_range(self.regrid_curvature_weight, "regrid_curvature_weight", 0.0, 10.0)
        p += in_range(self.jet_threshold, "jet_threshold", 1e-4, 0.5)
        p += in_range(self.handoff_fraction, "handoff_fraction", 1e-4, 1.0)
        p += in_range(self.impact_fraction, "impact_fraction", 1e-5, 0.5)
        p += in_range(self.contour_every, "contour_every", 1, 10_000_000)
        if any(r < 0 for r in self.wall_probe_radii):
            p.append(f"wall_probe_radii: radii must be >= 0 m, got {self.wall_probe_radii!r}")
        if self.wall_probe_radii and self.standoff is None:
            p.append("wall_probe_radii: there is no wall (standoff is None); set wall_probe_radii to ()")
        if self.geometry == BemGeometry.AXISYMMETRIC and self.shear.edge_velocity > 0:
            p.append("shear.edge_velocity: a background shear flow breaks axial symmetry; "
                     "set geometry to '3d' or edge_velocity to 0")
        if self.handoff_to_fluid and self.geometry == BemGeometry.THREE_D:
            p.append("handoff_to_fluid: the compressible hand-off takes the axisymmetric BEM state; "
                     "set geometry to 'axisymmetric'")
        if self.handoff_to_fluid and not self.stop_at_handoff:
            p.append("handoff_to_fluid: needs stop_at_handoff = true (the fluid solver continues the bubble)")
        return p


def check_case(case) -> list[str]:
    """Cross-section checks for the BEM (``case``: anything with bem, liquid, driving and fluid sections)."""
    p: list[str] = []
    if case.bem is None:
        return p
    b = case.bem
    if b.equilibrium_pressure is not None:
        pv = case.liquid.vapor_pressure if b.include_vapor else 0.0
        sigma = case.liquid.surface_tension if b.include_surface_tension else 0.0
        if b.equilibrium_pressure + 2.0 * sigma / b.R0 - pv < 0:
            p.append("bem.equilibrium_pressure: gives a negative gas pressure at R0 (below vapour pressure); "
                     "raise it or set p_gas0")
    if b.handoff_to_fluid and case.fluid is None:
        p.append("bem.handoff_to_fluid: needs a fluid section (the compressible solver that continues the bubble)")
    if b.p_gas0 == 0 and not b.include_vapor and min(case.driving.p0, case.driving.p1) <= 0:
        p.append("bem.p_gas0: an empty cavity needs a positive far-field pressure to collapse")
    return p


__all__ = ["BemConfig", "BemGeometry", "ShearFlowConfig", "check_case"]
