"""Paper Fig. 9: the wall jet of the fig08_submerged_jet run (the same Case, renamed; one run serves Figs. 8-10).

Outputs (report 'jet', gpucav/fluid/jetstats.py): radial-velocity profiles across the wall jet at r = 2 D
and beyond (fig09_wall_jet_profiles.png), the peak velocity u_m and outer half-velocity height n_half
against r, and their power-law exponents fitted over 3 <= r / D <= 7 (summary wall_jet_um_exponent,
wall_jet_nhalf_exponent), beside potential-flow thinning (u_m const, n ~ 1 / r) and Glauert's (1956) laminar
(u_m ~ r^-3/2, n ~ r^5/4) and the measured turbulent (u_m ~ r^-1.1, n ~ r^0.9) radial wall jet.  The r-z
default has r <= 6 D (fit over 3-5 D); the issue's domain +-8 D: --param half_width=8.  Parameters: those
of cases/fig08_submerged_jet.py.
"""
import importlib.util
from pathlib import Path

from gpucav.cases import apply_overrides

_spec = importlib.util.spec_from_file_location("fig08_submerged_jet", Path(__file__).with_name("fig08_submerged_jet.py"))
_fig08 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_fig08)

DESCRIPTION = "Fig. 9: wall-jet profiles, u_m and n_half vs r of the fig08 submerged jet (same run)"


def make_case(standoff: float = 5.0, cells_per_d: int = 12, dim3: bool = False, ambient: float = 1.0e5,
              half_width: float = 6.0, t_flow: float = 24.0, average_after: float = 12.0, wall_stretch: float = 0.0,
              precision: str = "float64", **overrides):
    case = _fig08.make_case(standoff=standoff, cells_per_d=cells_per_d, dim3=dim3, ambient=ambient,
                            half_width=half_width, t_flow=t_flow, average_after=average_after,
                            wall_stretch=wall_stretch, precision=precision)
    return apply_overrides(case, {"name": "fig09_wall_jet", "description": DESCRIPTION, **overrides})
