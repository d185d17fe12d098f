"""Case section for rigid dirt particles on the wall (paper sections 2.4.1-2.4.2, eq. 23-26).

World coordinates are the fluid grid's coordinates: index a of a position is grid axis a.  The
wall is the plane ``x[wall_axis] = wall_position`` with the liquid above it, ``wall_axis`` being
the last grid axis (z in 3D, y of a 2D planar grid, z = axis 1 of an r-z grid).  In 2D planar
runs a body is a prism of depth ``size`` along the out-of-plane axis (index 2): a cube is a square
rod, a sphere a cylinder; it moves in the plane (x, y, rotation about z), and the grid's forces
per unit depth are multiplied by that depth.  In r-z runs only a sphere on the axis is allowed,
moving along the axis.  SI units throughout.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

from ..schema import in_range, positive


class Shape(str, enum.Enum):
    """Body shape (its size is the cube edge or the sphere diameter)."""

    CUBE = "cube"
    SPHERE = "sphere"


class Report(str, enum.Enum):
    """Extra summary items and plots of the particle module (gpucav/particles/flowfield.py)."""

    NONE = "none"
    # a body in a wall shear flow driven by a sliding wall (Fig. 17): drag, lift, tumbling moment, the
    # stagnation and suction pressures next to body 0, the wake velocity behind it, the flow-field plot
    SHEAR = "shear"


class Load(str, enum.Enum):
    """Which measure of the hydrodynamic load moves the bodies (gpucav/particles/coupling.py)."""

    # wetted-surface traction from probes outside the body, extrapolated to it, with the liquid-film model under
    # a face on the wall: the choice for pressure-driven loads (the bubble cases; F = -V grad p exactly)
    SURFACE = "surface"
    # reaction of the Brinkman forcing summed over the cells: the discrete momentum balance, exact for a body at
    # rest in a steady flow and the better measure of viscous loads on coarse cells (O'Neill's sphere at 4 cells
    # per radius: force -24 % vs -38 % for the surface measure); no film model, and the fluid carried inside a
    # moving body adds its inertia to it
    PENALTY = "penalty"


class Adhesion(str, enum.Enum):
    """Adhesion (pull-off) law of a contact (Johnson, Contact Mechanics; Israelachvili ch. 17)."""

    NONE = "none"
    DMT = "dmt"  # pull-off F = 2 pi W R (Derjaguin-Muller-Toporov)
    JKR = "jkr"  # pull-off F = 1.5 pi W R (Johnson-Kendall-Roberts)


@dataclass(frozen=True)
class BodyConfig:
    """One rigid body: shape, size, density and initial state."""

    shape: Shape = Shape.CUBE
    size: float = 13.0e-6  # cube edge / sphere diameter [m]
    density: float = 2500.0  # [kg/m^3]
    position: tuple[float, float, float] = (0.0, 0.0, 6.5e-6)  # centre of mass at t = 0 [m]
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)  # initial rotation vector (axis * angle) [rad]
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # initial centre velocity [m/s]
    angular_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # initial omega, world frame [rad/s]
    fixed: bool = False  # held in place (forces still measured)

    def problems(self) -> list[str]:
        return positive(self.size, "size", "m") + positive(self.density, "density", "kg/m^3")


@dataclass(frozen=True)
class ContactConfig:
    """Penalty (spring-dashpot) wall contact with eq. 23 friction and optional adhesion.

    Normal: at every contact point (cube: its 8 corners, the lowest points of a convex
    polyhedron on a plane; sphere: its lowest point) below the wall, F_n = k_n delta - c_n d(delta)/dt >= -F_adh (delta the penetration).
    Tangential: a Cundall-Strack spring k_t xi (xi the accumulated slip while in contact) capped
    at mu(|v_t|) (F_n + F_adh), mu = mu_k + (mu_s - mu_k) exp(-beta |v_t|) (eq. 23); when capped the
    contact slides and xi is reset to the cap.  The body's time step is
    ``dt_factor * sqrt(m / k_n)`` (sub-cycled inside the coupled step).
    """

    stiffness: float = 1.0e5  # normal k_n per contact point [N/m]
    damping_ratio: float = 0.7  # c_n = 2 zeta sqrt(k_n m / n_points) [-]
    tangential_ratio: float = 0.5  # k_t / k_n [-]
    mu_s: float = 0.2  # static friction coefficient (eq. 23) [-]
    mu_k: float = 0.1  # kinetic friction coefficient (eq. 23) [-]
    beta: float = 1.0  # static-to-kinetic transition coefficient (eq. 23) [s/m]
    adhesion: Adhesion = Adhesion.NONE
    work_of_adhesion: float = 0.0  # W = gamma_1 + gamma_2 - gamma_12 [J/m^2]
    asperity_radius: float = 0.1e-6  # radius R in the pull-off law (sphere: its radius is used) [m]
    dt_factor: float = 0.05  # body step = dt_factor sqrt(m / k_n) [-]

    def problems(self) -> list[str]:
        p = positive(self.stiffness, "stiffness", "N/m") + in_range(self.damping_ratio, "damping_ratio", 0.0, 10.0)
        p += in_range(self.tangential_ratio, "tangential_ratio", 1e-3, 10.0)
        p += in_range(self.mu_s, "mu_s", 0.0, 10.0) + in_range(self.mu_k, "mu_k", 0.0, 10.0)
        p += in_range(self.beta, "beta", 0.0, 1e9) + in_range(self.work_of_adhesion, "work_of_adhesion", 0.0, 1e3)
        p += positive(self.asperity_radius, "asperity_radius", "m") + in_range(self.dt_factor, "dt_factor", 1e-4, 0.3)
        if self.mu_k > self.mu_s:
            p.append(f"mu_k: must be <= mu_s ({self.mu_s}), got {self.mu_k!r}")
        return p


@dataclass(frozen=True)
class CouplingConfig:
    """How the bodies and the fluid exchange (see gpucav/particles/coupling.py)."""

    penalty_time: float | None = None  # Brinkman relaxation time eta [s]; None: the fluid's first CFL step
    quadrature: int = 6  # Gauss points per face edge (cube) / per polar direction (sphere) [-]
    probe_offset: float = 1.0  # first pressure probe this many cells outside the surface [-]
    viscous_traction: bool = True  # add mu (grad u + grad u^T) . n when the fluid is viscous
    load: Load = Load.SURFACE  # which load measure moves the bodies (both are written to series.h5)
    # the forcing grows as sin^2(pi t / (2 ramp_time)) over [0, ramp_time]: a body put into a moving liquid
    # without the acoustic burst of stopping that liquid at once, which rings on in a closed box [s] (0: at once)
    ramp_time: float = 0.0
    # chi = clamp(1/2 - d/h - inset, 0, 1): 0.5 (inertial loads: the forced cells' volume is the body's) or -0.26
    # (viscous loads: the no-slip surface on the nominal one; coupling.INSET_VISCOUS) [cells]
    inset: float = 0.5

    def problems(self) -> list[str]:
        p = in_range(self.quadrature, "quadrature", 1, 64) + in_range(self.probe_offset, "probe_offset", 0.25, 4.0)
        p += in_range(self.inset, "inset", -1.0, 1.0)
        if self.penalty_time is not None:
            p += positive(self.penalty_time, "penalty_time", "s")
        if not (math.isfinite(self.ramp_time) and self.ramp_time >= 0):
            p.append(f"ramp_time: must be >= 0 s, got {self.ramp_time!r}")
        return p


@dataclass(frozen=True)
class ParticlesConfig:
    """Rigid particles: bodies, wall contact, gravity and fluid coupling."""

    bodies: tuple[BodyConfig, ...] = (BodyConfig(),)
    contact: ContactConfig = field(default_factory=ContactConfig)
    coupling: CouplingConfig = field(default_factory=CouplingConfig)
    wall: bool = True  # a contact wall at x[wall_axis] = wall_position
    wall_position: float = 0.0  # [m]
    gravity: tuple[float, float, float] | None = None  # [m/s^2]; None: 9.81 m/s^2 towards the wall
    toward: tuple[float, float, float] = (1.0, 0.0, 0.0)  # unit direction of particle_dx (away from the bubble) [-]
    detach_height: float = 0.05  # lift of the lowest point, in body sizes, that counts as off the wall [-]
    detach_duration: float = 1.0e-6  # ... for longer than this [s]
    report: Report = Report.NONE

    def problems(self) -> list[str]:
        p: list[str] = []
        if not self.bodies:
            p.append("bodies: at least one body is needed")
        if math.sqrt(sum(c * c for c in self.toward)) == 0:
            p.append("toward: must be a non-zero vector")
        return p + positive(self.detach_height, "detach_height") + positive(self.detach_duration, "detach_duration", "s")


def check_case(case) -> list[str]:
    """Cross-section checks of the particles against the fluid (duck-typed on ``case``)."""
    c = getattr(case, "particles", None)
    if c is None:
        return []
    p: list[str] = []
    f = case.fluid
    if f is None:
        return p  # stand-alone rigid bodies (contact and gravity only)
    geo = f.geometry.value
    if c.report == Report.SHEAR:
        slides = f.boundaries.sliding_walls
        top = f"{'xyz'[len(f.axes) - 1]}_hi"
        if not f.viscous or not any(sw.side == top and sw.velocity and sw.velocity[0] != 0 for sw in slides):
            p.append(f"particles.report: 'shear' needs a viscous fluid and a sliding wall on {top} (the side facing "
                     f"the particle wall) moving along x (fluid.boundaries.sliding_walls), which drives the shear flow")
        if geo not in ("2d_planar", "3d"):
            p.append(f"particles.report: 'shear' needs a 2d_planar or 3d grid, got fluid.geometry '{geo}'")
    if geo == "1d":
        p.append("particles: need a 2D or 3D fluid grid, got fluid.geometry '1d'")
    if geo == "2d_axisymmetric":
        for i, b in enumerate(c.bodies):
            if b.shape != Shape.SPHERE or abs(b.position[0]) > 0 or any(b.rotation) or any(b.angular_velocity):
                p.append(f"particles.bodies.{i}: an r-z grid takes only a non-rotating sphere on the axis "
                         f"(position[0] = 0)")
    for i, b in enumerate(c.bodies):
        dim = len(f.axes)
        for a in range(dim):
            lo, hi = f.axes[a].lo, f.axes[a].hi
            if not lo <= b.position[a] <= hi and not (geo == "2d_axisymmetric" and a == 0):
                p.append(f"particles.bodies.{i}.position: axis {a} value {b.position[a]!r} is outside the fluid "
                         f"grid [{lo}, {hi}]")
    return p


__all__ = ["Shape", "Adhesion", "Report", "Load", "BodyConfig", "ContactConfig", "CouplingConfig", "ParticlesConfig", "check_case"]
