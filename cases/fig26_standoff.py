"""Fig. 26 (paper 4.4): Fig. 18 bubble, 13 um cube at d = 10 um, standoff 20 um (--param standoff=25e-6 for the other run)."""
from gpucav.cases import apply_overrides, sibling

_recipe = sibling(__file__, "_bubble_particle")
bubble_particle_case = _recipe.bubble_particle_case

DESCRIPTION = ("Fig. 26 (paper 4.4): Fig. 18 bubble, 13 um cube at d = 10 um, standoff 20 um (--param standoff=25e-6 for the other run); coarse CPU cells 2.5 um (5 across the cube), GPU: --param cell=0.8e-6")


def make_case(cell: float = 2.5e-6, standoff: float = 20e-6, margin: float = _recipe.MARGIN, **overrides):
    case = bubble_particle_case("fig26_standoff", DESCRIPTION, d=10e-6, standoff=standoff, cell=cell,
                                margin=margin)
    return apply_overrides(case, overrides)
