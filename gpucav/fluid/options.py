"""Case section for the compressible multi-material fluid solver (``Case.fluid``).

Everything the solver can do is selectable here; everything it cannot do is
rejected by ``problems()`` so that a run never fails mid-way on a bad option.
SI units throughout.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import ClassVar

from ..materials import Eos, ideal_gas, stiffened_gas, tillotson
from ..schema import in_range, positive
from .event_config import ImpulsiveEvents


class Geometry(str, enum.Enum):
    """Grid geometry. Axisymmetric: axis 0 is r (r >= 0), axis 1 is z."""

    ONE_D = "1d"
    PLANAR_2D = "2d_planar"
    AXISYMMETRIC = "2d_axisymmetric"
    THREE_D = "3d"


class Riemann(str, enum.Enum):
    HLLC = "hllc"
    HLL = "hll"
    RUSANOV = "rusanov"


class Limiter(str, enum.Enum):
    FIRST_ORDER = "first_order"  # piecewise constant (no reconstruction)
    MINMOD = "minmod"
    VAN_LEER = "van_leer"
    MC = "mc"  # monotonised central


class WallPressure(str, enum.Enum):
    FACE = "face"  # normal-momentum flux of the wall face (the pressure the scheme puts on the wall)
    CELL = "cell"  # pressure of the first cell (half a cell off the wall)


class TimeScheme(str, enum.Enum):
    SSP_RK2 = "ssp_rk2"
    SSP_RK3 = "ssp_rk3"


class Clock(str, enum.Enum):
    """Where the eq. 22 time step and the simulated time live (gpucav/fluid/solver.py, kernels/fluid/clock.py)."""

    DEVICE = "device"  # on the device wherever the case allows (fluid-only stretches, time-independent sides): no host sync per step
    HOST = "host"  # every step's dt on the host (one host round trip per step)


class Boundary(str, enum.Enum):
    EXTRAPOLATION = "extrapolation"  # zero-gradient outflow
    WALL = "wall"  # rigid slip wall (mirror); the wall-pressure map is taken here
    NO_SLIP_WALL = "no_slip_wall"  # rigid wall, all velocity components mirrored (for viscous runs)
    SYMMETRY = "symmetry"  # mirror plane
    AXIS = "axis"  # r = 0 of an axisymmetric grid (mirror of u_r)
    PERIODIC = "periodic"
    FAR_FIELD = "far_field"  # non-reflecting characteristic boundary at p_inf(t) = Case.driving
    INFLOW = "inflow"  # prescribed velocity profile, material and density; pressure extrapolated
    # round orifice in a no-slip plate: the face velocity is prescribed (BoundaryConfig.inflow_* and .nozzle;
    # 0 outside the orifice = the plate), ghost = 2 u_face - u_inner (kernels/fluid/jet.py)
    NOZZLE = "nozzle"


class Profile(str, enum.Enum):
    UNIFORM = "uniform"
    PARABOLIC = "parabolic"  # u = u_max (1 - (s/radius)^2) inside radius, 0 outside
    TOP_HAT = "top_hat"  # u = u_max inside radius, 0 outside
    TANH = "tanh"  # u = u_max (1 + tanh(R / (4 theta) (R / s - s / R))) / 2 (Michalke), momentum thickness ~theta (nozzle.theta)


class FarFieldPressure(str, enum.Enum):
    """Target pressure of the far-field sides."""

    UNIFORM = "uniform"  # p_inf(t) (Case.driving)
    # Homann's exact axisymmetric stagnation-point flow against the wall side (strain a = nozzle.strain,
    # rho and nu of the inflow state): p_inf(t) - rho a^2 r^2 / 2 - 2 rho a nu (f^2 + f'), eta = n sqrt(a / nu)
    HOMANN = "homann"


class Report(str, enum.Enum):
    """Extra summary items the adapter computes at the end."""

    NONE = "none"
    RIEMANN_1D = "riemann_1d"  # 1D tube (background | first layer): p_star, u_star, L1_density_error, convergence_order
    JET = "jet"  # nozzle jet (gpucav/fluid/jetstats.py): centreline decay, spreading, wall-jet profiles, wall shear
    # cleaning run (fluid + particles + coating): peak_wall_impulse and where the wall peaks sit; the runner
    # writes the cleaning report (gpucav/report.py: report.md, cleaning_report.png, terminal)
    CLEANING = "cleaning"
    # free bubble (paper Fig. 18, gpucav/fluid/pressure_field.py): station extremes and suction interval,
    # decay_exponent_near / _far of p - p_inf along the line through the bubble centre, the Fig. 18 plot
    PRESSURE_FIELD = "pressure_field"
    # bubble collapsing at a wall (paper Fig. 7, gpucav/fluid/collapse.py): the re-entrant jet's and the ring
    # collapse's wall-pressure peaks (peak_wall_pressure_jet / _ring, t_peak_jet / _ring) from the largest
    # wall pressure of every step and the gas volume of every 10th step
    WALL_COLLAPSE = "wall_collapse"


AXIS_NAMES = ("x", "y", "z")
SIDES = ("x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi")
# fluid.relaxation_energy values (kernels/fluid/relax.py RELAX_ENERGY: the interface pressure of the relaxation work)
RELAXATION_ENERGY = ("frozen", "mean_pressure", "relaxed", "relaxed_mass")


@dataclass(frozen=True)
class AxisConfig:
    """One grid axis: [lo, hi] in ``cells`` cells, optionally clustered near ``cluster_at``.

    With ``stretch`` = beta > 0 the faces follow a sinh clustering map (gpucav.grid.sinh_faces):
    spacing is smallest at ``cluster_at`` and grows smoothly away from it (for clustering at an
    end, x = lo + L sinh(beta xi) / sinh(beta): largest / smallest spacing ~ cosh(beta)).
    """

    lo: float = 0.0  # [m]
    hi: float = 1.0  # [m]
    cells: int = 100  # [-]
    stretch: float = 0.0  # sinh clustering strength beta [-] (0: uniform)
    cluster_at: float = 0.0  # where cells are finest [m]

    def problems(self) -> list[str]:
        p = [] if self.hi > self.lo else [f"hi: must be > lo, got lo={self.lo}, hi={self.hi}"]
        p += in_range(self.cells, "cells", 1, 1 << 16) + in_range(self.stretch, "stretch", 0.0, 30.0)
        if self.stretch > 0 and not (self.lo <= self.cluster_at <= self.hi):
            p.append(f"cluster_at: must lie in [lo, hi] = [{self.lo}, {self.hi}], got {self.cluster_at}")
        return p


@dataclass(frozen=True)
class MaterialConfig:
    """One fluid material. Only the parameters of its ``eos`` are used."""

    name: str = "water"
    eos: Eos = Eos.TILLOTSON
    gamma: float = 1.4  # ideal / stiffened gas ratio of specific heats [-]
    p_inf: float = 0.0  # stiffened-gas stiffening pressure [Pa]
    omega: float = 0.28  # Tillotson [-]
    A: float = 2.20e9  # Tillotson [Pa]
    B: float = 9.54e9  # Tillotson [Pa]
    C: float = 1.48e10  # Tillotson [Pa]
    e0: float = 3.54e5  # Tillotson reference energy [m^2/s^2]
    p0: float = 1.0e5  # Tillotson reference pressure [Pa]
    rho0: float = 1000.0  # Tillotson reference density [kg/m^3]
    p_min: float | None = None  # pressure floor [Pa]; None: 1e-6 Pa for ideal gas, just above -p_inf for stiffened, -1e8 Tillotson
    viscosity: float = 0.0  # dynamic viscosity [Pa s] (eq. 11 mixture rule; needs FluidConfig.viscous)

    def problems(self) -> list[str]:
        p: list[str] = []
        if self.eos in (Eos.IDEAL_GAS, Eos.STIFFENED_GAS) and not self.gamma > 1.0:
            p.append(f"gamma: must be > 1, got {self.gamma}")
        if self.eos == Eos.STIFFENED_GAS and self.p_inf < 0:
            p.append(f"p_inf: must be >= 0 Pa, got {self.p_inf}")
        if self.eos == Eos.TILLOTSON:
            p += positive(self.omega, "omega") + positive(self.rho0, "rho0", "kg/m^3") + positive(self.A, "A", "Pa")
        if self.viscosity < 0:
            p.append(f"viscosity: must be >= 0 Pa s, got {self.viscosity}")
        return p

    def resolve(self):
        """The Mie-Grueneisen constants (gpucav.materials.MieGruneisen) of this material."""
        if self.eos == Eos.IDEAL_GAS:
            return ideal_gas(self.gamma, **({} if self.p_min is None else {"p_min": self.p_min}))
        if self.eos == Eos.STIFFENED_GAS:
            return stiffened_gas(self.gamma, self.p_inf, self.p_min)
        return tillotson(self.omega, self.A, self.B, self.C, self.e0, self.p0, self.rho0,
                           **({} if self.p_min is None else {"p_min": self.p_min}))


@dataclass(frozen=True)
class RegionState:
    """A pure-material state: material index, pressure, density, velocity.

    ``density`` None means: on the material's reference energy at this pressure
    (for Tillotson water: quiescent water at ``pressure``).
    """

    material: int = 0  # index into FluidConfig.materials [-]
    pressure: float = 1.0e5  # [Pa]
    density: float | None = None  # [kg/m^3]
    velocity: tuple[float, ...] = (0.0, 0.0, 0.0)  # [m/s], one value per axis used


@dataclass(frozen=True)
class Layer:
    """Cells whose centre coordinate along ``axis`` lies in [lo, hi) take ``state``."""

    UNBOUNDED: ClassVar[frozenset[str]] = frozenset({"lo", "hi"})  # fields where +-inf means "no bound"

    axis: int = 0
    lo: float = -math.inf  # [m] (-inf: unbounded)
    hi: float = math.inf  # [m] (inf: unbounded)
    state: RegionState = field(default_factory=RegionState)


@dataclass(frozen=True)
class Ellipsoid:
    """A gas (or any material) ellipsoid; axisymmetric grids use (r, z) = (0, centre[1]).

    ``cut_below`` (optional, [m]): along the last grid axis, the part of the body
    closer than this to the lower boundary is removed (the stand-in for a bubble
    flattened on a wall by a thin liquid layer).  The interface is smoothed over
    ``smoothing`` cells with a tanh profile (0: sharp, volume-fraction by sub-sampling).
    """

    center: tuple[float, ...] = (0.0, 0.0, 0.0)  # [m]
    radii: tuple[float, ...] = (1e-5, 1e-5, 1e-5)  # semi-axes [m]
    state: RegionState = field(default_factory=lambda: RegionState(material=1))
    smoothing: float = 0.0  # interface width [cells]
    cut_below: float | None = None  # [m]


@dataclass(frozen=True)
class InitialConfig:
    background: RegionState = field(default_factory=RegionState)
    layers: tuple[Layer, ...] = ()
    bubbles: tuple[Ellipsoid, ...] = ()


@dataclass(frozen=True)
class NozzleConfig:
    """Orifice of the NOZZLE sides (radius, peak speed, profile and inflow state: BoundaryConfig.inflow_*).

    Disturbances (kernels/fluid/jet.py), deterministic for a given ``seed``: ``longitudinal`` pulses the
    whole jet, u_n *= 1 + A sin(2 pi St U t / D); ``azimuthal`` (3D) adds modes m = 1..``modes`` in the shear
    layer, cos(m phi + phase_m) sin(omega_m t + psi_m), random phases, frequencies St (1 +- 0.25) U / D.
    """

    center: tuple[float, ...] = ()  # orifice centre on the face, one coordinate per transverse axis in increasing axis order [m]; () = 0
    theta: float = 0.0  # momentum thickness of the tanh profile [m]
    strain: float = 0.0  # tangential outer-flow strain a [1/s]: face u_t = a (x_t - center_t) (Homann stagnation flow)
    longitudinal: float = 0.0  # axial disturbance amplitude / inflow_speed [-]
    azimuthal: float = 0.0  # azimuthal disturbance amplitude per mode / inflow_speed (3D only) [-]
    modes: int = 4  # number of azimuthal modes m = 1..modes [-]
    strouhal: float = 0.4  # disturbance frequency f D / inflow_speed, D = 2 inflow_radius [-]
    seed: int = 0  # random phases / frequencies of the azimuthal modes [-]
    ramp: float = 0.0  # start-up time: the face velocity grows as sin^2(pi t / (2 ramp)) over [0, ramp] [s] (0: impulsive)

    def problems(self) -> list[str]:
        p = [] if self.theta >= 0 else [f"theta: must be >= 0 m, got {self.theta}"]
        p += [] if self.ramp >= 0 else [f"ramp: must be >= 0 s, got {self.ramp}"]
        p += in_range(self.longitudinal, "longitudinal", 0.0, 0.5) + in_range(self.azimuthal, "azimuthal", 0.0, 0.5)
        p += in_range(self.modes, "modes", 0, 32) + in_range(self.strouhal, "strouhal", 0.0, 10.0)
        return p


@dataclass(frozen=True)
class SlidingWall:
    """A no-slip wall side that slides in its own plane (Couette flow): the fluid's velocity on the face is
    ``velocity``, the ghost cells carry u_t = 2 U_t - u_inner (kernels/fluid/boundary.py)."""

    side: str = "z_hi"  # one of SIDES, a 'no_slip_wall' side
    velocity: tuple[float, ...] = (0.0, 0.0, 0.0)  # wall velocity, one value per grid axis; the normal one must be 0 [m/s]


@dataclass(frozen=True)
class BoundaryConfig:
    """Boundary kind of each grid side (unused sides of 1D/2D grids are ignored)."""

    UNBOUNDED: ClassVar[frozenset[str]] = frozenset({"inflow_radius"})  # inf means "no bound"

    x_lo: Boundary = Boundary.EXTRAPOLATION
    x_hi: Boundary = Boundary.EXTRAPOLATION
    y_lo: Boundary = Boundary.EXTRAPOLATION
    y_hi: Boundary = Boundary.EXTRAPOLATION
    z_lo: Boundary = Boundary.EXTRAPOLATION
    z_hi: Boundary = Boundary.EXTRAPOLATION
    inflow_state: RegionState = field(default_factory=RegionState)  # material/density/pressure of inflow
    inflow_speed: float = 0.0  # peak inflow normal speed into the domain [m/s]
    inflow_profile: Profile = Profile.UNIFORM
    inflow_radius: float = math.inf  # profile radius about the inflow side's origin [m] (inf: unbounded)
    # far field: None = plane characteristic condition (exact at normal incidence only); a point (one
    # coordinate per axis; r-z: (0, z0) on the axis) = radiation condition for waves leaving that point
    # (spherical in 3D / r-z, cylindrical in planar 2D; kernels/fluid/boundary.py): set it to the bubble
    # centre so that oblique outgoing waves and the incompressible near field pass out [m]
    far_field_origin: tuple[float, ...] | None = None
    far_field_pressure: FarFieldPressure = FarFieldPressure.UNIFORM
    # no_slip_wall ghosts: False = mirror (u_t -> -u_t: first-order viscous wall stress 2 mu u1 / dx); True =
    # the first ghost layer from the quadratic through u = 0 on the wall (second order, kernels/fluid/jet.py;
    # for a uniform spacing next to the wall)
    no_slip_second_order: bool = False
    nozzle: NozzleConfig = field(default_factory=NozzleConfig)
    sliding_walls: tuple[SlidingWall, ...] = ()  # no-slip sides moving tangentially (a sheared top wall)

    def kind(self, side: str) -> Boundary:
        return getattr(self, side)


@dataclass(frozen=True)
class ProbeConfig:
    """Point probes (cell nearest to each point) and the wall whose loads are mapped."""

    points: tuple[tuple[float, ...], ...] = ()  # [m]
    wall_side: str | None = None  # one of SIDES with kind wall; None: first wall side found
    impulse_reference: float | None = None  # p_ref of the impulse map int (p - p_ref) dt [Pa]; None: driving.p0
    wall_pressure: WallPressure = WallPressure.FACE  # where the wall map samples the pressure
    # wall-shear maps on the wall side (kernels/fluid/jet.py): tau_w every step, peak, RMS; probes: the wall
    # faces under ``points``; series fluid_tau_wall_max, fluid_tau_wall_probe<i>
    wall_shear: bool = False
    average_after: float | None = None  # report 'jet': time-average the velocity over the samples after this [s]; None: final field
    # impulsive wall events every step and the no-nuclei twin run (gpucav/fluid/event_config.py, events.py)
    events: ImpulsiveEvents | None = None


@dataclass(frozen=True)
class FluidConfig:
    """Compressible multi-material solver options (paper section 2.3)."""

    geometry: Geometry = Geometry.ONE_D
    axes: tuple[AxisConfig, ...] = (AxisConfig(),)
    materials: tuple[MaterialConfig, ...] = (MaterialConfig(),)
    riemann: Riemann = Riemann.HLLC
    limiter: Limiter = Limiter.VAN_LEER
    time_scheme: TimeScheme = TimeScheme.SSP_RK2
    low_mach: bool = False  # Thornber et al. 2008 velocity-jump scaling, single-phase faces only (alpha > 1-1e-6)
    thinc: bool = False  # THINC interface sharpening of the volume fractions (Shyue & Xiao 2014)
    thinc_beta: float = 2.0  # THINC steepness beta [-] (larger: sharper)
    viscous: bool = False  # Newtonian viscosity with the eq. 11 mixture rule mu = sum alpha_m mu_m
    alpha_min: float = 1.0e-8  # volume fraction of an absent material [-]
    relax_iterations: int = 12  # cap on Newton iterations of the pressure relaxation [-]
    relax_tolerance: float = 1.0e-10  # relative pressure tolerance of the relaxation [-]
    # interface pressure p_I of the relaxation's phase work e_m = e_m^0 - p_I (v_m - v_m^0)
    # (kernels/fluid/relax.py): 'frozen' p_I = the pre-relaxation mixture pressure (explicit), 'mean_pressure'
    # (p_hat + p) / 2, 'relaxed' p_I = the relaxed pressure (implicit), 'relaxed_mass' the same with the cell's
    # energy discrepancy given to the phases by mass fraction; default: today's kernels, bitwise
    relaxation_energy: str = "frozen"
    check_every: int = 1  # NaN / negativity check every this many steps [-] (device clock: after every graph_steps run)
    clock: Clock = Clock.DEVICE  # dt on the device ('device', where the case allows it) or on the host every step
    graph_steps: int = 16  # device clock: steps per host round trip (one CUDA graph of this many steps on CUDA) [-]
    # MPI: the stage's halo exchange is posted nonblocking and the face fluxes that read no ghost of an internal
    # block side are computed while it travels (FluidSolver.halo_overlap); false: the blocking per-axis exchange.
    # Bitwise the same result either way (tests/test_mpi.py); no effect on one rank
    halo_overlap: bool = True
    report: Report = Report.NONE
    boundaries: BoundaryConfig = field(default_factory=BoundaryConfig)
    initial: InitialConfig = field(default_factory=InitialConfig)
    probes: ProbeConfig = field(default_factory=ProbeConfig)

    @property
    def dim(self) -> int:
        return {Geometry.ONE_D: 1, Geometry.PLANAR_2D: 2, Geometry.AXISYMMETRIC: 2, Geometry.THREE_D: 3}[self.geometry]

    def problems(self) -> list[str]:
        p: list[str] = []
        d = self.dim
        if len(self.axes) != d:
            p.append(f"axes: geometry '{self.geometry.value}' needs {d} axes, got {len(self.axes)}")
        for i, a in enumerate(self.axes):
            p += [f"axes[{i}].{m}" for m in a.problems()]
        if not self.materials:
            p.append("materials: need at least one material")
        if len(self.materials) > 4:
            p.append(f"materials: at most 4 materials are supported (kernel register vectors), got {len(self.materials)}")
        for i, m in enumerate(self.materials):
            p += [f"materials[{i}].{msg}" for msg in m.problems()]
        p += in_range(self.thinc_beta, "thinc_beta", 0.1, 10.0)
        if self.viscous and not any(m.viscosity > 0 for m in self.materials):
            p.append("viscous: true but every material has viscosity 0; set materials[i].viscosity")
        p += in_range(self.alpha_min, "alpha_min", 1e-14, 1e-3)
        p += in_range(self.relax_iterations, "relax_iterations", 1, 100)
        p += in_range(self.relax_tolerance, "relax_tolerance", 1e-15, 1e-3)
        if self.relaxation_energy not in RELAXATION_ENERGY:
            p.append(f"relaxation_energy: must be one of {', '.join(RELAXATION_ENERGY)}, "
                     f"got {self.relaxation_energy!r}")
        p += in_range(self.check_every, "check_every", 1, 1_000_000)
        p += in_range(self.graph_steps, "graph_steps", 1, 100_000)
        n = len(self.materials)
        states = [("initial.background", self.initial.background)]
        states += [(f"initial.layers[{i}].state", L.state) for i, L in enumerate(self.initial.layers)]
        states += [(f"initial.bubbles[{i}].state", b.state) for i, b in enumerate(self.initial.bubbles)]
        b = self.boundaries
        if any(b.kind(side) in (Boundary.INFLOW, Boundary.NOZZLE) for side in SIDES[: 2 * d]):
            states += [("boundaries.inflow_state", b.inflow_state)]
        for name, s in states:
            if not 0 <= s.material < max(n, 1):
                p.append(f"{name}.material: must be in [0, {n - 1}], got {s.material}")
            elif s.density is None and self.materials[s.material].eos != Eos.TILLOTSON:
                p.append(f"{name}.density: required for a gas material (only Tillotson can derive it)")
            if s.density is not None and s.density <= 0:
                p.append(f"{name}.density: must be > 0 kg/m^3, got {s.density}")
        for i, L in enumerate(self.initial.layers):
            if not 0 <= L.axis < d:
                p.append(f"initial.layers[{i}].axis: must be in [0, {d - 1}], got {L.axis}")
        p += self._boundary_problems(d)
        if self.report == Report.RIEMANN_1D and (d != 1 or len(self.initial.layers) != 1):
            p.append("report: 'riemann_1d' needs a 1d grid with exactly one layer (the right state)")
        if self.probes.wall_shear and (d < 2 or wall_side(self) is None):
            p.append("probes.wall_shear: needs a 2d/3d grid with a wall side (probes.wall_side or a wall boundary)")
        if self.report == Report.JET and not any(b.kind(s) == Boundary.NOZZLE for s in SIDES[: 2 * d]):
            p.append("report: 'jet' needs a 'nozzle' side")
        if self.report == Report.CLEANING and (d < 2 or wall_side(self) is None):
            p.append("report: 'cleaning' needs a 2d/3d grid with a wall side (the wall maps it reports)")
        if self.report == Report.PRESSURE_FIELD and (d < 2 or not self.initial.bubbles
                                                     or not any(m.eos == Eos.IDEAL_GAS for m in self.materials)):
            p.append("report: 'pressure_field' needs a 2d/3d grid, an initial bubble (its centre is the origin of "
                     "the decay fits) and an ideal-gas material")
        if self.report == Report.WALL_COLLAPSE and (wall_side(self) is None
                                                    or not any(m.eos == Eos.IDEAL_GAS for m in self.materials)):
            p.append("report: 'wall_collapse' needs a wall side and an ideal-gas (bubble) material")
        if self.probes.wall_side is not None and self.probes.wall_side not in SIDES[: 2 * d]:
            p.append(f"probes.wall_side: must be one of {', '.join(SIDES[:2 * d])}, got {self.probes.wall_side!r}")
        return p

    def _boundary_problems(self, d: int) -> list[str]:
        p: list[str] = []
        b = self.boundaries
        for ax in range(d):
            lo, hi = b.kind(SIDES[2 * ax]), b.kind(SIDES[2 * ax + 1])
            if (lo == Boundary.PERIODIC) != (hi == Boundary.PERIODIC):
                p.append(f"boundaries.{SIDES[2 * ax]}: periodic must be set on both sides of axis {AXIS_NAMES[ax]}")
            for side, kind in ((SIDES[2 * ax], lo), (SIDES[2 * ax + 1], hi)):
                if kind == Boundary.AXIS and not (self.geometry == Geometry.AXISYMMETRIC and side == "x_lo"):
                    p.append(f"boundaries.{side}: 'axis' is only allowed on x_lo (r = 0) of a 2d_axisymmetric grid")
        nozzles = [s for s in SIDES[: 2 * d] if b.kind(s) == Boundary.NOZZLE]
        if b.inflow_profile == Profile.TANH and any(b.kind(s) == Boundary.INFLOW for s in SIDES[: 2 * d]):
            p.append("boundaries.inflow_profile: 'tanh' is for 'nozzle' sides only (the 'inflow' kind has no theta)")
        if nozzles:
            if d < 2:
                p.append("boundaries: a 'nozzle' side needs a 2d/3d grid")
            if b.inflow_profile == Profile.TANH and not b.nozzle.theta > 0:
                p.append("boundaries.nozzle.theta: the tanh profile needs a momentum thickness > 0 m")
            if b.nozzle.center and len(b.nozzle.center) != d - 1:
                p.append(f"boundaries.nozzle.center: need {d - 1} coordinates (the face's transverse axes), "
                         f"got {len(b.nozzle.center)}")
            if (b.nozzle.longitudinal > 0 or b.nozzle.azimuthal > 0) and not math.isfinite(b.inflow_radius):
                p.append("boundaries.nozzle: disturbances need a finite inflow_radius (their frequency is St U / 2R)")
        if b.far_field_pressure == FarFieldPressure.HOMANN:
            ws = wall_side(self)
            if self.geometry != Geometry.AXISYMMETRIC or ws not in ("y_lo", "y_hi"):
                p.append("boundaries.far_field_pressure: 'homann' needs a 2d_axisymmetric grid with its wall on y_lo or y_hi")
            if not b.nozzle.strain > 0:
                p.append("boundaries.far_field_pressure: 'homann' needs nozzle.strain > 0 (the strain rate a)")
            m = b.inflow_state.material
            if 0 <= m < len(self.materials) and not self.materials[m].viscosity > 0:
                p.append("boundaries.far_field_pressure: 'homann' needs a viscous inflow material")
        p += self._sliding_problems(d)
        o = b.far_field_origin
        if o is not None:
            if d == 1:
                p.append("boundaries.far_field_origin: only for 2d/3d grids (a 1d far field is exact already)")
            elif len(o) != d:
                p.append(f"boundaries.far_field_origin: need {d} coordinates (one per axis), got {len(o)}")
            elif not all(math.isfinite(float(c)) for c in o):
                p.append(f"boundaries.far_field_origin: must be finite, got {o}")
            elif self.geometry == Geometry.AXISYMMETRIC and float(o[0]) != 0.0:
                p.append(f"boundaries.far_field_origin: on an axisymmetric grid the origin must be on the axis "
                         f"(r = 0), got r = {o[0]}")
        if self.geometry == Geometry.AXISYMMETRIC and self.axes:
            if self.axes[0].lo < 0:
                p.append(f"axes[0].lo: r must be >= 0 on an axisymmetric grid, got {self.axes[0].lo}")
            if self.axes[0].lo == 0 and b.x_lo != Boundary.AXIS:
                p.append("boundaries.x_lo: an axisymmetric grid starting at r = 0 needs x_lo = 'axis'")
        return p


    def _sliding_problems(self, d: int) -> list[str]:
        p: list[str] = []
        b = self.boundaries
        seen = set()
        for i, sw in enumerate(b.sliding_walls):
            at = f"boundaries.sliding_walls.{i}"
            if sw.side not in SIDES[: 2 * d]:
                p.append(f"{at}.side: must be one of {', '.join(SIDES[:2 * d])}, got {sw.side!r}")
                continue
            if sw.side in seen:
                p.append(f"{at}.side: {sw.side!r} is listed twice")
            seen.add(sw.side)
            if b.kind(sw.side) != Boundary.NO_SLIP_WALL:
                p.append(f"{at}.side: {sw.side!r} is '{b.kind(sw.side).value}', only a 'no_slip_wall' can slide")
            if len(sw.velocity) != d:
                p.append(f"{at}.velocity: need {d} components (one per grid axis), got {len(sw.velocity)}")
            elif not all(math.isfinite(float(v)) for v in sw.velocity):
                p.append(f"{at}.velocity: must be finite, got {sw.velocity}")
            elif float(sw.velocity[SIDES.index(sw.side) // 2]) != 0.0:
                p.append(f"{at}.velocity: the component normal to {sw.side!r} must be 0 (a sliding wall does not "
                         f"move into the fluid), got {sw.velocity}")
            if b.no_slip_second_order:
                p.append(f"{at}: not with boundaries.no_slip_second_order (its ghost assumes a wall at rest)")
            if self.probes.wall_shear and wall_side(self) == sw.side:
                p.append(f"{at}: the wall-shear map (probes.wall_shear) assumes a wall at rest; map another side")
        return p


def wall_side(cfg: FluidConfig) -> str | None:
    """The configured wall side (``probes.wall_side``), else the first side whose kind is a wall, else None."""
    if cfg.probes.wall_side is not None:
        return cfg.probes.wall_side
    for side in SIDES[: 2 * cfg.dim]:
        if cfg.boundaries.kind(side) in (Boundary.WALL, Boundary.NO_SLIP_WALL):
            return side
    return None


def check_case(case) -> list[str]:
    """Cross-section checks of a Case (duck-typed: reads ``case.fluid`` and ``case.coating``).

    The fluid needs a wall side when a coating reads its wall pressures."""
    if getattr(case, "fluid", None) is None or getattr(case, "coating", None) is None:
        return []
    return [] if wall_side(case.fluid) else ["fluid.boundaries: the coating needs a 'wall' side for the wall-pressure map"]


__all__ = ["FluidConfig", "Geometry", "Riemann", "Limiter", "TimeScheme", "Boundary", "Profile", "AxisConfig",
           "NozzleConfig", "FarFieldPressure", "SlidingWall",
           "MaterialConfig", "RegionState", "Layer", "Ellipsoid", "InitialConfig", "BoundaryConfig", "ProbeConfig",
           "SIDES", "AXIS_NAMES", "Report", "WallPressure", "wall_side", "check_case"]
