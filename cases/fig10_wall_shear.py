"""Paper Fig. 10: the wall shear of the fig08_submerged_jet run (the same Case, renamed; one run serves Figs. 8-10).

Outputs: the wall-shear map tau_w(r, t) at every output sample as a space-time image beside the wall
shear and the first cell's radial velocity at r = 2 D against time (fig10_wall_shear_history.png); the
wall-shear peak and RMS maps (VTK stream fluid_wall, summary peak_wall_shear, rms_wall_shear_max,
wall_shear_*_r2D) and probe series fluid_tau_wall_probe<i> at r = 0, 1, 2, 3, 4 D.  Parameters: those of
cases/fig08_submerged_jet.py.
"""
from gpucav.cases import renamed, sibling

DESCRIPTION = "Fig. 10: wall shear tau_w(r, t) and near-wall radial velocity at r = 2 D of the fig08 submerged jet (same run)"

make_case = renamed(sibling(__file__, "fig08_submerged_jet"), "fig10_wall_shear", DESCRIPTION)
