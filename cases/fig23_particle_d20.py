"""Fig. 23 (paper 4.3): Fig. 18 bubble 25 um above the wall, 13 um cube at d = 20 um (3D half domain)."""
from gpucav.cases import apply_overrides, sibling

_recipe = sibling(__file__, "_bubble_particle")
bubble_particle_case = _recipe.bubble_particle_case

DESCRIPTION = ("Fig. 23 (paper 4.3): Fig. 18 bubble 25 um above the wall, 13 um cube at d = 20 um (3D half domain); coarse CPU cells 2.5 um (5 across the cube), GPU: --param cell=0.8e-6")


def make_case(cell: float = 2.5e-6, standoff: float = 25e-6, margin: float = _recipe.MARGIN, **overrides):
    case = bubble_particle_case("fig23_particle_d20", DESCRIPTION, d=20e-6, standoff=standoff, cell=cell,
                                margin=margin)
    return apply_overrides(case, overrides)
