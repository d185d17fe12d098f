"""The nuclei's Case section (``Case.nuclei``): tracked Euler-Lagrange bubbles (paper section 2.2.1-2.2.2)."""
from __future__ import annotations

import enum
from dataclasses import dataclass, field

from ..driving import DrivingPressure
from ..schema import in_range, positive
from .conversion_options import ConversionConfig, conversion_problems


class SizeDistribution(str, enum.Enum):
    """Equilibrium-radius distribution of seeded nuclei."""

    MONODISPERSE = "monodisperse"  # every R0 = R_median
    LOG_NORMAL = "log_normal"  # ln R0 ~ N(ln R_median, ln_sigma^2), clipped to [R_min, R_max]
    POWER_LAW = "power_law"  # p(R0) ~ R0^-power_exponent on [R_min, R_max]


class NucleiReport(str, enum.Enum):
    """Extra summary items of the nuclei module (computed at the end of a run)."""

    NONE = "none"
    # low-frequency sound speed of a bubbly layer: arrival times of the pulse peak at fluid probes 0 and 1
    # (keys sound_speed, reference_speed, wood_speed, void_fraction; see adapter.sound_speed_report)
    SOUND_SPEED = "sound_speed"
    # spherical cloud about cloud_center: per radial shell, mean collapse time and peak pressure against the
    # isolated-bubble ODE under the same driving (see adapter.cloud_report)
    CLOUD = "cloud"


class BubbleSoundSpeed(str, enum.Enum):
    """The sound speed c of eq. 15 (its compressibility terms: R'/c, R/(rho c) d(p_B - p_enc)/dt)."""

    # the liquid's: the other nuclei's compliance is carried by the grid (two-way coupling), so a local mixture
    # speed would count it twice; and Wood's speed uses the local pressure in its gas term, which goes to a few
    # m/s once p_enc < 0 (tension), where eq. 15 turns singular (R' > c)
    LIQUID = "liquid"
    # the local Wood mixture speed of the other nuclei's sampled void (the paper's c_m): for one-way runs or runs
    # that stay in compression
    MIXTURE = "mixture"


class ReferenceField(str, enum.Enum):
    """The far-field pressure each bubble of the interacting-bubble reference (report 'cloud') is driven by."""

    UNIFORM = "uniform"  # the reference drive p_ref(t) itself, the same at every bubble (an incompressible far field)
    # the incident field of the spherically symmetric wave about cloud_center whose centre value is p_ref(t): at
    # distance r, p(r, t) = c / (2 r) int_{t - r/c}^{t + r/c} p_ref(s) ds (c the liquid's; linear acoustics, the
    # field regular at the centre).  What a compressible grid driven to p_ref at the centre has at the bubbles
    # before they act (cases/bubble_cloud_collapse.py)
    SPHERICAL_WAVE = "spherical_wave"


class StepLimit(str, enum.Enum):
    """How the two-way nuclei limit the coupled flow step (NucleiSolver.max_dt)."""

    # from the deposited field: dt <= coupling_cfl / omega_g, omega_g^2 = 4 pi c^2 max_cells rho_R / (1 - alpha)
    # (rho_R = sum R_b W_b: the largest eigenvalue of the lagged liquid-compression feedback is bounded by it; a
    # collapsing nucleus, R -> 0, adds ~nothing), and the void change per step max_cells (|alpha'| dt +
    # |alpha''| dt^2 / 2) <= max_void_change.  Neither term holds the flow at the last radii of a sub-grid collapse.
    GRID = "grid"
    # per bubble (the issue-11 limits): dt <= max_volume_change R / (3 |R'|) and dt <= coupling_cfl / omega_c,
    # omega_c^2 = 3 (k p_g + alpha rho c^2) / (rho R^2), maxima over all bubbles
    BUBBLE = "bubble"


@dataclass(frozen=True)
class Nucleus:
    """One nucleus placed by hand."""

    position: tuple[float, float, float] = (0.0, 0.0, 0.0)  # centre [m]
    R0: float = 10e-6  # radius at t = 0 [m]
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # [m/s]
    equilibrium_pressure: float | None = None  # liquid pressure it is in equilibrium with at R0 [Pa]; None: NucleiConfig's

    def problems(self) -> list[str]:
        return positive(self.R0, "R0", "m")


@dataclass(frozen=True)
class SizeConfig:
    """A size distribution."""

    distribution: SizeDistribution = SizeDistribution.LOG_NORMAL
    R_median: float = 10e-6  # median (monodisperse: the) radius [m]
    ln_sigma: float = 0.3  # standard deviation of ln R0 [-]
    R_min: float = 1e-6  # smallest radius [m]
    R_max: float = 100e-6  # largest radius [m]
    power_exponent: float = 3.0  # exponent of the power law [-]

    def problems(self) -> list[str]:
        p = positive(self.R_median, "R_median", "m") + positive(self.R_min, "R_min", "m")
        if not self.R_max > self.R_min:
            p.append(f"R_max: must be > R_min, got {self.R_max} <= {self.R_min}")
        return p + in_range(self.ln_sigma, "ln_sigma", 0.0, 5.0)


@dataclass(frozen=True)
class SeedRegion:
    """Random nuclei, uniform in a box, with a size distribution (numpy's PCG64 with ``seed``)."""

    lo: tuple[float, float, float] = (0.0, 0.0, 0.0)  # box corner [m]
    hi: tuple[float, float, float] = (1e-3, 1e-3, 1e-3)  # opposite corner [m]
    count: int = 0  # number of nuclei [-]
    sphere: bool = False  # keep only the ball inscribed in the box (a spherical cloud)
    cylinder: bool = False  # keep only the cylinder inscribed in the box about its z axis (an r-z domain) [-]
    min_spacing: float = 0.0  # reject candidates closer than this to an accepted one [m] (O(n^2): clouds only)
    size: SizeConfig = field(default_factory=SizeConfig)
    seed: int = 1
    # > 0 on every axis: a regular lattice instead, one nucleus at the centre of each of the nx x ny x nz equal
    # sub-boxes of [lo, hi] (count, sphere and min_spacing ignored; sizes still drawn from ``size``) [-]
    lattice: tuple[int, int, int] = (0, 0, 0)

    @property
    def total(self) -> int:
        """Number of nuclei the region seeds."""
        return self.lattice[0] * self.lattice[1] * self.lattice[2] if min(self.lattice) > 0 else self.count

    def problems(self) -> list[str]:
        p = in_range(self.count, "count", 0, 10**8)
        if any(n < 0 for n in self.lattice) or (max(self.lattice) > 0 and min(self.lattice) == 0):
            p.append(f"lattice: must be all 0 (random seeding) or all > 0, got {self.lattice}")
        if any(not b > a for a, b in zip(self.lo, self.hi)):
            p.append(f"hi: must exceed lo on every axis, got lo={self.lo}, hi={self.hi}")
        return p


@dataclass(frozen=True)
class InflowInjection:
    """Nuclei injected at a rate through part of a face (uniform on the rectangle [lo, hi] of that face)."""

    side: str = "x_lo"  # grid side the nuclei enter through
    lo: tuple[float, float, float] = (0.0, 0.0, 0.0)  # rectangle corner on the face [m]
    hi: tuple[float, float, float] = (0.0, 1e-3, 1e-3)  # opposite corner [m]
    rate: float = 0.0  # nuclei per second [1/s]
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # initial velocity [m/s]
    size: SizeConfig = field(default_factory=SizeConfig)
    seed: int = 2
    radius: float = 0.0  # > 0: only the disc of this radius about the rectangle's centre on the face (a round orifice) [m]

    def problems(self) -> list[str]:
        p = [] if self.rate >= 0 else [f"rate: must be >= 0 1/s, got {self.rate}"]
        if self.side not in ("x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"):
            p.append(f"side: must be one of x_lo..z_hi, got {self.side!r}")
        if self.radius < 0:
            p.append(f"radius: must be >= 0 m, got {self.radius}")
        return p


@dataclass(frozen=True)
class NucleiConfig:
    """Tracked nuclei: eq. 15 radial dynamics, eq. 16-17 motion, Gaussian projection onto the fluid grid."""

    bubbles: tuple[Nucleus, ...] = ()  # nuclei placed by hand
    regions: tuple[SeedRegion, ...] = ()  # random seeding
    inflow: InflowInjection | None = None  # injection through a face
    capacity: int = 0  # device slots [-]; 0: seeded count + injections over t_end (+10 %)
    equilibrium_pressure: float = 101325.0  # default liquid pressure the nuclei are in equilibrium with at R0 [Pa]
    polytropic_k: float = 1.4  # gas polytropic exponent (eq. 6) [-]
    include_vapor: bool = True
    include_surface_tension: bool = True
    include_viscosity: bool = True
    two_way: bool = True  # deposit the void fraction, its rate and the drag reaction into the fluid
    self_correction: bool = True  # remove the bubble's own deposited near field from p_enc (Maeda & Colonius 2018)
    # the self-correction with the kernel width's rate (sigma = kernel_width R for R > dx_ref shrinks and grows
    # with the bubble: its smoothed potential changes by that too; kernels/nuclei/dynamics.py correct_pressure).
    # 3D only (the r-z ring correction has no such term yet).  Off: the former correction, which at R > dx_ref
    # leaves rho R R'^2 / (2 sigma sqrt(pi)) of the bubble's own field in p_enc (issue 12, docs/notes/issue12-after-down.md)
    self_correction_width_rate: bool = False
    correction_lag: float = 1.0  # the self-correction relaxes to its incompressible value over lag * sigma / c (0: at once) [-]
    kernel_width: float = 1.0  # sigma = kernel_width * max(dx_ref, R), dx_ref = (dx dy dz)^(1/3) [-]
    max_stencil: int = 6  # cap on the stencil half-width ceil(3 sigma / dx) (of the ratio 1e-12 low) [cells]
    move: bool = True  # integrate the motion (eq. 16); False pins the nuclei
    sound_speed: BubbleSoundSpeed = BubbleSoundSpeed.LIQUID  # c of eq. 15 (see BubbleSoundSpeed)
    lift_coefficient: float = 0.5  # C_L of eq. 16 [-]
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)  # [m/s^2]
    rtol: float = 1e-6  # sub-step relative tolerance [-]
    atol_radius: float = 1e-12  # absolute tolerance on R and on positions [m]
    atol_velocity: float = 1e-7  # absolute tolerance on the bubble velocity [m/s]
    max_substeps: int = 20000  # sub-step tries per bubble per flow step; past it: 8 forced steps, counted [-]
    step_limit: StepLimit = StepLimit.GRID  # how the two-way nuclei limit the flow step (see StepLimit)
    # step_limit 'bubble': dt <= this * R / (3 |dR/dt|) over all bubbles [-]
    max_volume_change: float = 0.05
    # step_limit 'grid': the deposited void fraction may change by at most this per flow step in any cell (the
    # rate held / extrapolated over the step makes the liquid's compression err by up to that change) [-]
    max_void_change: float = 0.02
    # limits the flow step (two-way): dt <= this / omega, the in-phase bubble-liquid oscillation the lagged
    # explicit coupling must resolve; 'grid': omega_g from the radius density, 'bubble': omega_c^2 =
    # 3 (k p_g + alpha rho_l c_l^2) / (rho_l R^2) per bubble (see StepLimit) [-]
    coupling_cfl: float = 0.4
    alpha_max: float = 0.5  # void fraction used in the sources is clipped here [-]
    reference_ode: bool = False  # summary: compare nucleus 0 with the gpucav.bubble Keller-Herring ODE at p = driving
    # the p_inf(t) the references (reference_ode, report 'cloud': isolated-bubble ODE and interacting bubbles) are
    # driven by; None: Case.driving.  For a case whose far-field drive is pre-compensated for the domain's
    # acoustics (cases/bubble_cloud_collapse.py), the drive that arrives at the cloud
    reference_driving: DrivingPressure | None = None
    reference_field: ReferenceField = ReferenceField.UNIFORM  # report 'cloud': see ReferenceField
    # report 'cloud': also the same nuclei as interacting bubbles whose interaction arrives a travel time d/c late
    # (cloud_reference.retarded_cloud; keys shell{k}_*_retarded; up to 64 nuclei: ~8 s for 31 over 6.5 us, cost ~N^2)
    retarded_reference: bool = False
    # a nucleus that outgrows the grid becomes resolved gas of the fluid and back (gpucav/nuclei/conversion.py)
    conversion: ConversionConfig | None = None
    report: NucleiReport = NucleiReport.NONE  # extra summary items
    cloud_center: tuple[float, float, float] = (0.0, 0.0, 0.0)  # report 'cloud': centre of the cloud [m]
    cloud_radius: float = 0.0  # report 'cloud': radius of the cloud [m]; 0: the farthest nucleus from the centre
    shells: int = 4  # report 'cloud': radial shells of equal thickness [-]

    def problems(self) -> list[str]:
        p = in_range(self.polytropic_k, "polytropic_k", 1.0, 5.0 / 3.0)
        p += in_range(self.kernel_width, "kernel_width", 0.1, 10.0) + in_range(self.max_stencil, "max_stencil", 1, 32)
        p += in_range(self.rtol, "rtol", 1e-12, 1e-2) + positive(self.atol_radius, "atol_radius", "m")
        p += positive(self.atol_velocity, "atol_velocity", "m/s") + in_range(self.max_substeps, "max_substeps", 8, 10**8)
        p += positive(self.max_volume_change, "max_volume_change") + in_range(self.alpha_max, "alpha_max", 0.0, 0.9)
        p += in_range(self.max_void_change, "max_void_change", 1e-6, 0.5)
        p += positive(self.equilibrium_pressure, "equilibrium_pressure", "Pa") + in_range(self.capacity, "capacity", 0, 10**9)
        p += in_range(self.shells, "shells", 1, 1000) + positive(self.coupling_cfl, "coupling_cfl")
        if self.cloud_radius < 0:
            p.append(f"cloud_radius: must be >= 0 m, got {self.cloud_radius}")
        return p


def check_case(case) -> list[str]:
    """Cross-section checks: nuclei need a uniform 3D Cartesian or r-z fluid grid (r-z: from the axis, nuclei
    still 3D points with z along the axis, ring-kernel deposit; gpucav/nuclei/axisym.py)."""
    nc = getattr(case, "nuclei", None)
    if nc is None:
        return []
    fl = getattr(case, "fluid", None)
    if fl is None:
        return ["nuclei: needs a fluid section (the nuclei sample and drive the fluid grid)"]
    p = []
    geo = fl.geometry.value
    if geo not in ("3d", "2d_axisymmetric"):
        p.append(f"nuclei: needs fluid.geometry '3d' or '2d_axisymmetric', got {geo!r}")
    if geo == "2d_axisymmetric":
        if fl.boundaries.kind("x_lo").value != "axis" or fl.axes[0].lo != 0.0:
            p.append("nuclei: an r-z grid must start at the axis (fluid.axes.0.lo = 0, boundaries.x_lo = 'axis')")
        if nc.inflow is not None and nc.inflow.side not in ("y_lo", "y_hi"):
            p.append(f"nuclei.inflow.side: on an r-z grid only the axial sides y_lo / y_hi, got {nc.inflow.side!r}")
        if nc.report != NucleiReport.NONE:
            p.append(f"nuclei.report: {nc.report.value!r} needs a 3D grid")
        if nc.self_correction_width_rate:
            p.append("nuclei.self_correction_width_rate: needs a 3D grid (the r-z ring correction has no width-rate term)")
    for a, ax in enumerate(fl.axes):
        if getattr(ax, "stretch", 0.0):
            p.append(f"nuclei: fluid.axes.{a} must be uniform (stretch 0) for the nuclei kernels")
    if nc.report == NucleiReport.SOUND_SPEED:
        if len(fl.probes.points) < 2:
            p.append("nuclei.report: 'sound_speed' needs two fluid.probes.points (upstream, downstream)")
        if nc.two_way is False:
            p.append("nuclei.report: 'sound_speed' needs nuclei.two_way")
    p += conversion_problems(case)
    if not (nc.bubbles or any(r.total for r in nc.regions) or (nc.inflow is not None and nc.inflow.rate > 0)):
        p.append("nuclei: no nuclei (set bubbles, regions or inflow)")
    return p


__all__ = ["BubbleSoundSpeed", "ConversionConfig", "NucleiConfig", "NucleiReport", "Nucleus", "SeedRegion", "InflowInjection", "SizeConfig", "SizeDistribution", "StepLimit", "check_case"]
