"""Paper Figs. 8-10 (section 3.2): a submerged round water jet from a nozzle plate impinging on a wall.

Jet: D = 0.5 mm, V0 = 100 m/s (the nozzle pressure drop dP = rho V0^2 / 2 = 5 MPa), Re = V0 D / nu = 5.0e4,
Mach V0 / c = 0.067 (Tillotson water, c = 1483 m/s).  The paper gives no jet numbers; these are those of
issue 13's example, inside the range of cleaning / erosion-test cavitating jets (orifices 0.4-2 mm driven
by 5-35 MPa, ASTM G134 and Soyama, "Cavitating jet: a review", Appl. Sci. 10 (2020) 7280).  Cavitation
number sigma = (P_amb - P_v) / dP with P_v = 2340 Pa: 0.0195 at the default P_amb = 0.1 MPa (a
supercavitating jet if it cavitated; the next issue raises P_amb towards sigma ~ 0.3-1, e.g. --param
ambient=3e6 gives 0.60).  This case has no cavitation model: the fluid is single-phase water.

Geometry: the orifice (tanh profile, momentum thickness theta) is centred on the nozzle plate (z = 0, no-slip
outside the orifice); the wall (no-slip, mapped: pressure and shear) at z = standoff D; the side (r or
|x|, |y| = half_width D) is the characteristic far field at P_amb with the radiation memory about the
stagnation point.  ``free=True`` replaces the wall by a far field (the free-jet variant for the centreline
decay and spreading rate over x/D = 8-12: use standoff >= 13).  Disturbances: the longitudinal mode
(amplitude 2 % of V0 at St_D = 0.4; the jet starts over 2 D / V0 with a sin^2 ramp, an impulsive start
sends a rho c V0 ~ 150 MPa water-hammer pulse) rolls the shear layer up into rings; in 3D the azimuthal modes
m = 1..4 (2 % each, seed 0) seed the streamwise vortices.

r-z (default, CPU): 12 cells per D, r <= 6 D, standoff 5 D: ~4300 cells, t_end = 24 D / V0 = 120 us (the
jet reaches the wall at ~10.5 D / V0 -- wall-centre pressure above P_amb + dP / 2 -- and the wall-jet head,
tau_w > 500 Pa, passes r = 3 / 5 / 7 D at ~15.4 / 20.4 / 28.3 D / V0 with half_width=8), ~1.5 min on 2 cores.
3D (``dim3=True``, GPU): full azimuth, no symmetry planes, --param cells_per_d=24 (wall spacing D / 24;
wall_stretch=2.2 brings the wall spacing to ~D / 48 by a sinh clustering), domain
+-8 D (half_width=8).  Statistics (report 'jet', gpucav/fluid/jetstats.py) are time averages over the
output samples after ``average_after`` D / V0.  That window is split at its midpoint (jet_mean_split_t;
jet_mean_samples_half2 samples in the second half): a wall-jet station r / D = 2, 3, ... is settled when u_m
of the two half-window means differ by <= 5 % of u_m (wall_jet_um_half_change_rKD; wall_jet_settled_count),
and the Glauert exponents (wall_jet_um_exponent, wall_jet_nhalf_exponent) are fitted over the settled
stations within 3-7 D (and >= 2 D inside the side) only, wall_jet_fit_count of them, NaN with fewer than 3 (a
front that has not passed the outer stations gives no exponent; the summary log says why).  A restart from a
checkpoint written before the split existed reports the halves as unknown (jet_mean_halves_known = 0).
fig09_wall_jet and fig10_wall_shear use this run.

Lower sound speed (``--param sound_speed=500``, m/s; default: real water): the carrier flow is incompressible,
but the acoustic CFL on the D / 48 wall cells sets dt ~ 2 ns; a Tillotson liquid with c = 500 m/s (Mach 0.2,
same density and viscosity, see water()) takes ~2.6x fewer steps.  r-z at 12 cells/D, +-8 D, 60 D / V0,
statistics over 36-60 D / V0 (session 9): wall-jet u_m, n_half at r = 3..7 D and the mean wall shear there
within 2.7 % of real water, potential core and centreline within 0.2 %, arrival at the wall unchanged; at
r = 2 D (the turning region) u_m +7.9 % and the mean wall shear +8.9 %; c = 750 m/s (Mach 0.13) gives 0.35-0.5
of each difference (r = 2 D: +2.8 %, +3.3 %), near the Ma^2 ratio 0.37 (Ma: 0.50).  Not for cavitating runs:
bubble collapse and water hammer need the real c.
"""
import math

from gpucav.cases import apply_overrides
from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, Precision, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  MaterialConfig, NozzleConfig, ProbeConfig, Profile, RegionState, Report)
from gpucav.materials import TILLOTSON_WATER
from gpucav.schema import ConfigError

DESCRIPTION = ("Figs. 8-10: D = 0.5 mm, V0 = 100 m/s submerged water jet (Re 5e4) on a wall at 5 D (r-z; 3D with "
               "dim3=True): axial velocity, vorticity, wall-jet profiles, wall pressure and shear maps")

D = 0.5e-3  # nozzle diameter [m]
V0 = 100.0  # jet velocity [m/s]
MU = 1.0e-3  # water viscosity [Pa s]
RHO = 1000.0  # [kg/m^3]
P_VAPOUR = 2340.0  # [Pa]


MIN_SOUND_SPEED = 3.0 * V0  # the slowest liquid allowed: jet Mach <= 1/3 (density changes ~ Ma^2 ~ 11 %) [m/s]


def jet_numbers(ambient: float, sound_speed: float | None = None) -> dict[str, float]:
    """D, V0, Re, dP = rho V0^2 / 2, sigma = (P_amb - P_v) / dP, Mach = V0 / c (c: ``sound_speed`` or real
    Tillotson water's at P_amb)."""
    dp = 0.5 * RHO * V0 * V0
    m = water(ambient, sound_speed).resolve()
    c = math.sqrt(float(m.sound_speed_squared_rp(_rho(m, ambient), ambient)))
    return {"D": D, "V0": V0, "Re": RHO * V0 * D / MU, "dP": dp, "sigma": (ambient - P_VAPOUR) / dp, "c": c,
            "Mach": V0 / c}


def _rho(m, p: float) -> float:
    from gpucav.materials import density_from_pressure
    return density_from_pressure(m, p)


def water(ambient: float = 1.0e5, sound_speed: float | None = None) -> MaterialConfig:
    """The liquid: the paper's Tillotson water, or with ``sound_speed`` [m/s] a slower ("weakly compressible")
    Tillotson liquid: A, B, C scaled by one factor (the same cold-curve shape, B/A and C/A of water), reference
    pressure p0 = ``ambient`` and rho0 = 1000 kg/m^3, A chosen so that c^2 = A / rho0 + omega p0 / rho0 is
    exactly ``sound_speed``^2 at (rho0, P_amb, e0); omega, e0, viscosity unchanged, so the density at P_amb
    (1000 kg/m^3) and the viscosity are water's.  A Tillotson liquid rather than a stiffened gas: the case's
    states stay 'quiescent liquid at this pressure' (RegionState without density, e = e0), the pressure floor
    and the energy coupling are those of water, and only the bulk modulus changes."""
    if sound_speed is None:
        return MaterialConfig(name="water", viscosity=MU)
    c = float(sound_speed)
    if not (math.isfinite(c) and c >= MIN_SOUND_SPEED):
        raise ConfigError(f"sound_speed: must be a finite liquid sound speed >= 3 V0 = {MIN_SOUND_SPEED:g} m/s "
                          f"(jet Mach V0 / c <= 1/3; real water: leave it out, c = 1483 m/s), got {sound_speed!r}")
    w = TILLOTSON_WATER
    rho0, omega = w["rho0"], w["omega"]
    A = rho0 * c * c - omega * ambient
    k = A / w["A"]
    return MaterialConfig(name=f"water_c{c:g}", viscosity=MU, omega=omega, A=A, B=k * w["B"], C=k * w["C"],
                          e0=w["e0"], p0=float(ambient), rho0=rho0)


def make_case(standoff: float = 5.0, cells_per_d: int = 12, dim3: bool = False, free: bool = False,
              ambient: float = 1.0e5, half_width: float = 6.0, t_flow: float = 24.0, average_after: float = 12.0,
              wall_stretch: float = 0.0, precision: str = "float64", sound_speed: float | None = None,
              **overrides) -> Case:
    """``standoff``, ``half_width`` in D; ``t_flow``, ``average_after`` in D / V0; ``wall_stretch``: sinh
    clustering of the axial cells towards the wall (2.2: wall spacing ~0.5 of the mean); ``sound_speed``
    [m/s]: a slower liquid (same density and viscosity, see water()), e.g. 500 for jet Mach 0.2; left out:
    real Tillotson water (Mach 0.067)."""
    if isinstance(sound_speed, str):  # --param sound_speed=500 arrives as text (its default is None)
        try:
            sound_speed = float(sound_speed)
        except ValueError:
            raise ConfigError(f"sound_speed: expected a number of m/s, got {sound_speed!r}") from None
    n_d = int(cells_per_d)
    # wall_stretch beta > 0: sinh clustering towards the wall (spacing there ~ beta / sinh(beta) of the mean)
    dz_axis = AxisConfig(0.0, standoff * D, int(round(standoff * n_d)), stretch=wall_stretch,
                         cluster_at=standoff * D)
    theta = max(D / 8.0, 3.0 * D / n_d)  # D / theta = 8 at 24 cells per D, >= 3 cells
    nozzle = NozzleConfig(theta=theta, longitudinal=0.02, azimuthal=0.02 if dim3 else 0.0, modes=4, strouhal=0.4,
                          seed=0, ramp=2.0 * D / V0)
    liquid = water(ambient, sound_speed)
    top = Boundary.FAR_FIELD if free else Boundary.NO_SLIP_WALL
    common = dict(inflow_state=RegionState(0, ambient), inflow_speed=V0, inflow_radius=0.5 * D,
                  inflow_profile=Profile.TANH, nozzle=nozzle, no_slip_second_order=True)
    if dim3:
        L = half_width * D
        n = int(round(2 * half_width * n_d))
        axes = (AxisConfig(-L, L, n), AxisConfig(-L, L, n), dz_axis)
        b = BoundaryConfig(x_lo=Boundary.FAR_FIELD, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.FAR_FIELD,
                           y_hi=Boundary.FAR_FIELD, z_lo=Boundary.NOZZLE, z_hi=top,
                           far_field_origin=(0.0, 0.0, standoff * D), **common)
        geometry, wall = Geometry.THREE_D, "z_hi"
        probes = tuple((r * D, 0.0, standoff * D) for r in (0.0, 1.0, 2.0, 3.0, 4.0))
    else:
        axes = (AxisConfig(0.0, half_width * D, int(round(half_width * n_d))), dz_axis)
        b = BoundaryConfig(x_lo=Boundary.AXIS, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.NOZZLE, y_hi=top,
                           far_field_origin=(0.0, standoff * D), **common)
        geometry, wall = Geometry.AXISYMMETRIC, "y_hi"
        probes = tuple((r * D, standoff * D) for r in (0.0, 1.0, 2.0, 3.0, 4.0))
    fluid = FluidConfig(geometry=geometry, axes=axes, materials=(liquid,), viscous=True, low_mach=True,
                        boundaries=b, initial=InitialConfig(background=RegionState(0, ambient)),
                        probes=ProbeConfig(points=probes, wall_side=None if free else wall, wall_shear=not free,
                                           average_after=average_after * D / V0),
                        report=Report.JET)
    t_end = t_flow * D / V0
    case = Case(name="fig08_submerged_jet", description=DESCRIPTION, precision=Precision(precision),
                time=TimeConfig(t_end=t_end, cfl=0.3 if dim3 else 0.4), output=OutputConfig(samples=240, checkpoints=2, vtk_frames=4),
                liquid=LiquidConfig(density=RHO, viscosity=MU, vapor_pressure=P_VAPOUR,
                                    **({} if sound_speed is None else {"sound_speed": float(sound_speed)})),
                driving=DrivingPressure(kind=DriveKind.CONSTANT, p0=ambient), fluid=fluid)
    return apply_overrides(case, overrides)
