"""Paper Fig. 16: the fig03 bubble in a thin Blasius layer (5 m/s at 10 um), standoffs 15-60 um (3D BEM).

Same two entry points as cases/fig15_shear_thick.py (whose script part this
file reuses): ``make_case`` for ``gpucav run`` once the 3D solver is wired,
``python cases/fig16_shear_thin.py --out DIR`` to run
``run_shear_case`` of fig15_shear_thick.py directly. At 25-60 um the bubble
sits in the uniform outer flow (shear parameter 0, as the caption says).
"""
from __future__ import annotations

from gpucav.cases import sibling
from gpucav.config import Case

DESCRIPTION = "Fig. 16: fig03 bubble in a Blasius layer 5 m/s / 10 um, standoff 25 um (3D BEM; 15-60 um by script)"
EDGE_VELOCITY, THICKNESS = 5.0, 10e-6
PAPER_SIGMA = {15e-6: 0.042, 25e-6: 0.0, 40e-6: 0.0, 60e-6: 0.0}  # Fig. 16 caption
TAG = "fig16"


def make_case(**overrides) -> Case:
    return _fig15().shear_case("fig16_shear_thin", DESCRIPTION, EDGE_VELOCITY, THICKNESS, overrides)


def _fig15():
    return sibling(__file__, "fig15_shear_thick")


if __name__ == "__main__":
    _fig15().main(edge_velocity=EDGE_VELOCITY, thickness=THICKNESS, paper_sigma=PAPER_SIGMA, tag=TAG)
