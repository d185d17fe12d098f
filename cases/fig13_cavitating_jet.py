"""Paper Figs. 11-13 (section 3.2): the submerged jet of fig08_submerged_jet cavitating, with and without nuclei.

The jet, nozzle, wall, grid and disturbances are those of cases/fig08_submerged_jet.py (D = 0.5 mm, V0 = 100 m/s,
dP = rho V0^2 / 2 = 5 MPa, Re 5e4, wall at 5 D), at an ambient pressure set by the cavitation number
sigma = (P_amb - P_v) / dP (default 0.3: P_amb = 1.50 MPa).  Nuclei (log-normal radii, median 5 um, ln-sigma 0.3,
3-20 um, in equilibrium at P_amb) are present in the host liquid (``host_density`` per m^3, uniform over the
domain) and carried in by the jet (``jet_density`` per m^3 of nozzle flow, injected over the orifice disc at
rate jet_density x pi D^2 / 4 x V0, with the jet speed); they are two-way coupled Euler-Lagrange bubbles
(eq. 15-17; on the r-z grid 3D points with a ring-kernel deposit, gpucav/nuclei/axisym.py).

The same case run carries the jet without nuclei (fluid.probes.events.baseline: the same fluid a second time, same
grid, initial state, nozzle disturbances and time steps, no sources).  Impulsive events are counted every fluid
step on the device (gpucav/fluid/events.py): the RMS of p_w - P_amb at the impingement centre of the no-nuclei
run over (rms_after, events_after] D / V0 sets p_thr = P_amb + 5 RMS, and over (events_after, t_flow] D / V0 every
wall face of both runs counts its up-crossings of p_thr and keeps its peak pressure, impulse and excess impulse.
Summary: peak / rms_wall_pressure_with(out)_nuclei, impulsive_events_centre / map_with(out)_nuclei, ...; plots:
fig13_wall_center_pressure.png (both runs, every step), wall_event_maps.png, wall_events.h5 (the maps) and, with VTK
frames, nuclei_snapshots.png (nuclei coloured by radius over the vorticity).

r-z (default, CPU): 12 cells per D, r <= 6 D, 24 D / V0.  3D (``dim3=True``, GPU): fig08's 3D set-up (full
azimuth, azimuthal modes m = 1..4 seeding the streamwise vortices), ``cells_per_d`` and ``half_width`` as there; see
the README for the command.
"""
import math
from dataclasses import replace

from gpucav.cases import apply_overrides, sibling
from gpucav.config import Case
from gpucav.fluid.event_config import ImpulsiveEvents
from gpucav.fluid.options import Eos, MaterialConfig
from gpucav.nuclei.conversion_options import ConversionConfig
from gpucav.nuclei.options import InflowInjection, NucleiConfig, SeedRegion, SizeConfig, SizeDistribution

DESCRIPTION = ("Figs. 11-13: the fig08 jet at cavitation number sigma = 0.3 with seeded and injected nuclei, and the "
               "same jet without nuclei in the same run: impulsive wall pressures at the centre and over the wall")

JET = sibling(__file__, "fig08_submerged_jet")
D, V0, RHO, P_VAPOUR = JET.D, JET.V0, JET.RHO, JET.P_VAPOUR


def make_case(sigma: float = 0.3, host_density: float = 3.0e10, jet_density: float = 1.0e11, R_median: float = 5e-6,
              nuclei: bool = True, standoff: float = 5.0, cells_per_d: int = 12, dim3: bool = False,
              half_width: float = 6.0, t_flow: float = 24.0, rms_after: float = 12.0, events_after: float = 16.0,
              seed: int = 1, conversion: bool = False, precision: str = "float64", **overrides) -> Case:
    """``sigma``: cavitation number; ``host_density`` / ``jet_density``: nuclei per m^3 of host liquid / of jet flow;
    ``nuclei=False``: the plain jet (no twin); ``t_flow``, ``rms_after``, ``events_after`` in D / V0;
    ``conversion``: nuclei that outgrow the grid become resolved air and back (nuclei.conversion, issue 12; 3D
    only so far), which adds an ideal-gas air material to the fluid of both runs."""
    dp = 0.5 * RHO * V0 * V0
    ambient = P_VAPOUR + float(sigma) * dp
    base = JET.make_case(standoff=standoff, cells_per_d=cells_per_d, dim3=dim3, ambient=ambient,
                         half_width=half_width, t_flow=t_flow, average_after=rms_after, precision=precision)
    L, H = half_width * D, standoff * D
    events = ImpulsiveEvents(threshold_rms=5.0, rms_after=rms_after * D / V0, events_after=events_after * D / V0,
                             baseline=bool(nuclei))
    fluid = replace(base.fluid, probes=replace(base.fluid.probes, events=events))
    if conversion:
        air = MaterialConfig(name="air", eos=Eos.IDEAL_GAS, gamma=1.4, viscosity=1.8e-5)
        fluid = replace(fluid, materials=fluid.materials + (air,))
    nuc = None
    if nuclei:
        size = SizeConfig(distribution=SizeDistribution.LOG_NORMAL, R_median=R_median, ln_sigma=0.3, R_min=3e-6,
                          R_max=20e-6)
        volume = math.pi * L * L * H if not dim3 else 4.0 * L * L * H
        host = SeedRegion(lo=(-L, -L, 0.0), hi=(L, L, H), count=int(round(host_density * volume)), cylinder=not dim3,
                          size=size, seed=int(seed))
        R = 0.5 * D
        rate = jet_density * math.pi * R * R * V0
        inflow = InflowInjection(side="z_lo" if dim3 else "y_lo", lo=(-R, -R, 0.0), hi=(R, R, 0.0), radius=R,
                                 rate=rate, velocity=(0.0, 0.0, V0), size=size, seed=int(seed) + 1)
        # the coupled step limit is the default nuclei.step_limit 'grid' (from the deposited field): the per-bubble
        # one ('bubble') held the step of both jets at picoseconds through every sub-micron collapse
        nuc = NucleiConfig(regions=(host,), inflow=inflow, equilibrium_pressure=ambient, gravity=(0.0, 0.0, 0.0),
                           kernel_width=1.0, conversion=ConversionConfig() if conversion else None)
    case = base.replace(name="fig13_cavitating_jet", description=DESCRIPTION, fluid=fluid, nuclei=nuc)
    return apply_overrides(case, overrides)
