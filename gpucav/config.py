"""The typed Case: the whole run as data.

A Case is a tree of frozen dataclasses.  Shared sections (time, output,
liquid, driving pressure, spherical bubble) live here; each solver module owns
its own section in ``gpucav/<module>/options.py`` and it is plugged in below.
All quantities are SI: m, s, kg, Pa, K, J.  ``Case.from_dict`` rejects unknown
keys with a did-you-mean hint, ``Case.validate()`` returns every problem at
once, ``Case.to_dict()`` round-trips.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, replace
from typing import ClassVar

from .schema import ConfigError, from_dict, in_range, positive, to_dict, validate_tree
from .driving import DriveKind, DrivingPressure
from .bubble.options import BubbleModel, SphericalBubbleConfig
from .fluid.options import FluidConfig
from .fluid.options import check_case as check_fluid
from .fluid.event_config import check_events
from .coating.options import CoatingConfig
from .coating.options import check_case as check_coating
from .bem.options import BemConfig
from .bem.options import check_case as check_bem
from .particles.options import ParticlesConfig
from .particles.options import check_case as check_particles
from .nuclei.options import NucleiConfig
from .nuclei.options import check_case as check_nuclei


def check_time_step(case) -> list[str]:
    """time.cfl against the fluid grid's dimension: the update is unsplit, so the Courant numbers of the axes add
    (eq. 22 takes dt = cfl dx_min / (|u| + c)) and dim x cfl must stay <= 1 (MUSCL + SSP-RK2/RK3, the linear
    stability bound of its upwind part).  In 3D at cfl 0.4 (sum 1.2) an odd-even (pi, pi, pi) mode grew ~1.26x
    per step over a whole 12^3 grid once the step sat at the limit (nuclei_single_bubble at dx = 2 R_max)."""
    fl = getattr(case, "fluid", None)
    if fl is None or fl.dim * case.time.cfl <= 1.0 + 1e-12:
        return []
    return [f"time.cfl: {case.time.cfl:g} is too large for a {fl.dim}D fluid grid: the unsplit update adds the "
            f"axes' Courant numbers, so {fl.dim} x cfl must stay <= 1 (use time.cfl <= {1.0 / fl.dim:.2f})"]


#: each module's cross-section checks (in its options.py), run by Case.validate once every section is valid
CROSS_SECTION_CHECKS = (check_time_step, check_fluid, check_events, check_bem, check_coating, check_nuclei,
                        check_particles)


class Precision(str, enum.Enum):
    """Floating-point width of device arrays."""

    FLOAT32 = "float32"
    FLOAT64 = "float64"


@dataclass(frozen=True)
class TimeConfig:
    """Time span and stepping control."""

    UNBOUNDED: ClassVar[frozenset[str]] = frozenset({"dt_max"})  # fields where inf means "no bound"

    t_end: float = 1e-5  # final physical time [s]
    cfl: float = 0.4  # CFL number for explicit grid solvers (eq. 22) [-]
    dt_max: float = math.inf  # cap on the coupled step [s] (inf: unbounded)
    max_steps: int = 10_000_000  # hard cap on coupled steps [-]

    def problems(self) -> list[str]:
        p = positive(self.t_end, "t_end", "s") + in_range(self.cfl, "cfl", 1e-6, 1.0)
        p += positive(self.dt_max, "dt_max", "s") + positive(self.max_steps, "max_steps")
        return p


@dataclass(frozen=True)
class OutputConfig:
    """What is written and how often (counts over [0, t_end])."""

    samples: int = 400  # time-series samples written to series.h5 [-]
    vtk_frames: int = 0  # VTK snapshots (0: none) [-]
    checkpoints: int = 4  # checkpoints written during the run (plus one at the end) [-]
    plots: bool = True  # write PNG plots at the end

    def problems(self) -> list[str]:
        p = in_range(self.samples, "samples", 1, 10_000_000)
        p += in_range(self.vtk_frames, "vtk_frames", 0, 100_000)
        p += in_range(self.checkpoints, "checkpoints", 0, 100_000)
        return p


@dataclass(frozen=True)
class LiquidConfig:
    """Incompressible-liquid properties used by the spherical bubble, BEM and nuclei."""

    density: float = 1000.0  # rho_l [kg/m^3]
    sound_speed: float = 1500.0  # c_l [m/s] (Keller-Herring / Gilmore)
    viscosity: float = 1.0e-3  # dynamic viscosity mu_l [Pa s]
    surface_tension: float = 0.0728  # sigma [N/m]
    vapor_pressure: float = 2340.0  # p_v [Pa] (water at 20 C)
    tait_b: float = 3.046e8  # Tait B for Gilmore's liquid [Pa]
    tait_n: float = 7.15  # Tait exponent for Gilmore's liquid [-]
    tait_reference_pressure: float = 101325.0  # p_ref of Gilmore's Tait liquid, where rho = density [Pa]

    def problems(self) -> list[str]:
        p = positive(self.density, "density", "kg/m^3") + positive(self.sound_speed, "sound_speed", "m/s")
        for name in ("viscosity", "surface_tension", "vapor_pressure"):
            if getattr(self, name) < 0:
                p.append(f"{name}: must be >= 0, got {getattr(self, name)!r}")
        p += positive(self.tait_b, "tait_b", "Pa") + positive(self.tait_n, "tait_n")
        if not self.tait_reference_pressure + self.tait_b > 0:
            p.append(f"tait_reference_pressure: must be > -tait_b, got {self.tait_reference_pressure!r}")
        return p


@dataclass(frozen=True)
class Case:
    """A complete run.  Optional sections switch modules on."""

    name: str = "case"
    description: str = ""
    precision: Precision = Precision.FLOAT64
    time: TimeConfig = field(default_factory=TimeConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    liquid: LiquidConfig = field(default_factory=LiquidConfig)
    driving: DrivingPressure = field(default_factory=DrivingPressure)
    bubble: SphericalBubbleConfig | None = None
    fluid: FluidConfig | None = None
    bem: BemConfig | None = None
    coating: CoatingConfig | None = None
    particles: ParticlesConfig | None = None
    nuclei: NucleiConfig | None = None

    @classmethod
    def from_dict(cls, data: dict) -> "Case":
        return from_dict(cls, data)

    def to_dict(self) -> dict:
        return to_dict(self)

    def validate(self) -> list[str]:
        """Every problem, each as 'section.field: message'."""
        p = validate_tree(self)
        if not any((self.bubble, self.fluid, self.bem, self.coating, self.particles)):
            p.append("case: no module is switched on (set bubble, fluid, bem, coating or particles)")
        if not p:  # cross-section checks assume each section is valid on its own
            for check in CROSS_SECTION_CHECKS:
                p += check(self)
        return p

    def checked(self) -> "Case":
        """Return self, or raise ConfigError with every problem."""
        problems = self.validate()
        if problems:
            raise ConfigError(problems)
        return self

    def replace(self, **changes) -> "Case":
        return replace(self, **changes)


__all__ = [
    "Case", "TimeConfig", "OutputConfig", "LiquidConfig", "DrivingPressure", "SphericalBubbleConfig",
    "Precision", "DriveKind", "BubbleModel", "ConfigError", "FluidConfig", "CoatingConfig", "BemConfig",
]
