"""Paper Fig. 9: the wall jet of the fig08_submerged_jet run (the same Case, renamed; one run serves Figs. 8-10).

Outputs (report 'jet', gpucav/fluid/jetstats.py): radial-velocity profiles across the wall jet at r = 2 D
and beyond (fig09_wall_jet_profiles.png), the peak velocity u_m and outer half-velocity height n_half
against r, and their power-law exponents fitted over the settled stations (u_m of the averaging window's
two halves within 5 %, see cases/fig08_submerged_jet.py) with 3 <= r / D <= 7 and >= 2 D inside the side
(summary wall_jet_um_exponent, wall_jet_nhalf_exponent; NaN with fewer than 3 such stations), beside
potential-flow thinning (u_m const, n ~ 1 / r) and Glauert's (1956) laminar (u_m ~ r^-3/2, n ~ r^5/4) and the
measured turbulent (u_m ~ r^-1.1, n ~ r^0.9) radial wall jet.  The r-z default has r <= 6 D: only 3 and 4 D
qualify, so no exponent; the issue's domain +-8 D (--param half_width=8): 3-6 D.  Parameters: those of
cases/fig08_submerged_jet.py.
"""
from gpucav.cases import renamed, sibling

DESCRIPTION = "Fig. 9: wall-jet profiles, u_m and n_half vs r of the fig08 submerged jet (same run)"

make_case = renamed(sibling(__file__, "fig08_submerged_jet"), "fig09_wall_jet", DESCRIPTION)
