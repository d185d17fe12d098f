"""``Case.nuclei.conversion``: a nucleus that outgrows the grid becomes resolved gas of the fluid, and back
(gpucav/nuclei/conversion.py says how)."""
from __future__ import annotations

from dataclasses import dataclass

from ..schema import in_range, positive


DOWN_VELOCITIES = ("region", "shifted")


@dataclass(frozen=True)
class ConversionConfig:
    """Nucleus <-> resolved gas pocket.  Lengths in units of the cell size dx_ref = (dx dy dz)^(1/3)."""

    # up: a growing nucleus (dR/dt > 0) converts when R > up_radius dx_ref ...
    up_radius: float = 1.0  # [cells]
    # ... or when its sampled neighbourhood void fraction (own share included) exceeds this [-]
    up_void_fraction: float = 0.3
    # down: a shrinking pocket (dV/dt < 0) converts back when R_eq < down_radius dx_ref (a pocket born smaller
    # than that must first grow past it: no flip-back right after an up-conversion) ...
    down_radius: float = 1.0  # [cells]
    # ... or when at most this many of its cells hold more than half gas (a fragment) [cells]
    down_cells: int = 0
    gas_material: int = -1  # fluid material the gas becomes; -1: the first ideal gas of fluid.materials
    gas_temperature: float = 293.15  # temperature of a nucleus' gas at R0, for its mass p_g0 V0 / (R_gas T) [K]
    gas_constant: float = 287.05  # specific gas constant R_gas of the nucleus gas (air) [J/(kg K)]
    # a cell belongs to a pocket where the gas volume fraction exceeds this; the pocket is that connected set
    # of cells grown by ``margin`` cells (its smeared interface) [-]
    alpha_cut: float = 2.0e-2
    margin: int = 2  # [cells]
    check_every: int = 1  # steps between the checks of the tracked pockets (volume, rate, down test) [-]
    # steps between scans of the whole grid for gas pockets nobody tracks (initial bubbles, fragments); 0: never.
    # A scan copies the gas fraction of the grid to the host (cost ~ a primitive copy) [-]
    scan_every: int = 0
    # down: the liquid velocity put where the pocket was.  'region' (default): in the pocket's region (the cells
    # whose pressure becomes p_inf + the smoothed field) the pocket's mean velocity plus the smoothed source flow
    # of the nucleus, outside it the grid's velocity minus (sharp - smoothed) field.  'shifted' (before session 9):
    # minus (sharp - smoothed) everywhere, which inside R takes off the homologous gas flow R' r / R that a smeared
    # mixture pocket does not have (its centre cells then moved outward at +4.5 .. +6.8 m/s while the nucleus
    # collapses: tension, p -> 0 there, on 12^3; docs/notes/issue12-after-down.md)
    down_velocity: str = "region"
    sub_samples: int = 8  # sub-samples per axis of a cell cut by the sphere, for its gas fraction [-]
    spare_slots: int = 16  # nucleus slots kept for pockets that no nucleus made (scans) [-]

    def problems(self) -> list[str]:
        p = positive(self.up_radius, "up_radius") + positive(self.down_radius, "down_radius")
        p += in_range(self.up_void_fraction, "up_void_fraction", 1e-6, 0.9) + in_range(self.down_cells, "down_cells", 0, 10**6)
        p += positive(self.gas_temperature, "gas_temperature", "K") + positive(self.gas_constant, "gas_constant", "J/(kg K)")
        p += in_range(self.alpha_cut, "alpha_cut", 1e-12, 0.5) + in_range(self.margin, "margin", 0, 8)
        p += in_range(self.check_every, "check_every", 1, 10**6) + in_range(self.scan_every, "scan_every", 0, 10**9)
        p += in_range(self.sub_samples, "sub_samples", 1, 32) + in_range(self.spare_slots, "spare_slots", 0, 10**7)
        if self.down_velocity not in DOWN_VELOCITIES:
            p.append(f"down_velocity: must be one of {', '.join(DOWN_VELOCITIES)}, got {self.down_velocity!r}")
        if self.gas_material < -1:
            p.append(f"gas_material: must be -1 (first ideal gas) or a material index, got {self.gas_material}")
        return p


def gas_material_index(conv: ConversionConfig, fluid) -> int:
    """Index of the fluid material the converted gas becomes (-1 if there is none)."""
    if conv.gas_material >= 0:
        return conv.gas_material
    return next((m for m, mc in enumerate(fluid.materials) if mc.eos.value == "ideal_gas"), -1)


def conversion_problems(case) -> list[str]:
    """Cross-section checks of nuclei.conversion (called by nuclei.options.check_case)."""
    nc = case.nuclei
    conv = getattr(nc, "conversion", None)
    if conv is None:
        return []
    fl = case.fluid
    p = []
    g = gas_material_index(conv, fl)
    if g < 0:
        p.append("nuclei.conversion: needs an ideal-gas material in fluid.materials (the resolved gas)")
    elif g >= len(fl.materials) or fl.materials[g].eos.value != "ideal_gas":
        p.append(f"nuclei.conversion.gas_material: {conv.gas_material} is not an ideal-gas material of fluid.materials")
    elif len(fl.materials) < 2:
        p.append("nuclei.conversion: needs a liquid material besides the gas in fluid.materials")
    if not nc.two_way:
        p.append("nuclei.conversion: needs nuclei.two_way (the resolved gas is two-way by nature)")
    if fl.geometry.value != "3d":
        p.append(f"nuclei.conversion: needs fluid.geometry '3d' (r-z not yet), got {fl.geometry.value!r}")
    return p


__all__ = ["ConversionConfig", "conversion_problems", "gas_material_index"]
