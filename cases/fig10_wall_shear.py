"""Paper Fig. 10: the wall shear of the fig08_submerged_jet run (the same Case, renamed; one run serves Figs. 8-10).

Outputs: the wall-shear map tau_w(r, t) at every output sample as a space-time image beside the wall
shear and the first cell's radial velocity at r = 2 D against time (fig10_wall_shear_history.png); the
wall-shear peak and RMS maps (VTK stream fluid_wall, summary peak_wall_shear, rms_wall_shear_max,
wall_shear_*_r2D) and probe series fluid_tau_wall_probe<i> at r = 0, 1, 2, 3, 4 D.  Parameters: those of
cases/fig08_submerged_jet.py.
"""
import importlib.util
from pathlib import Path

from gpucav.cases import apply_overrides

_spec = importlib.util.spec_from_file_location("fig08_submerged_jet", Path(__file__).with_name("fig08_submerged_jet.py"))
_fig08 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_fig08)

DESCRIPTION = "Fig. 10: wall shear tau_w(r, t) and near-wall radial velocity at r = 2 D of the fig08 submerged jet (same run)"


def make_case(standoff: float = 5.0, cells_per_d: int = 12, dim3: bool = False, ambient: float = 1.0e5,
              half_width: float = 6.0, t_flow: float = 24.0, average_after: float = 12.0, wall_stretch: float = 0.0,
              precision: str = "float64", **overrides):
    case = _fig08.make_case(standoff=standoff, cells_per_d=cells_per_d, dim3=dim3, ambient=ambient,
                            half_width=half_width, t_flow=t_flow, average_after=average_after,
                            wall_stretch=wall_stretch, precision=precision)
    return apply_overrides(case, {"name": "fig10_wall_shear", "description": DESCRIPTION, **overrides})
