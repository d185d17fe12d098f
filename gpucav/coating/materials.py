"""Material constants for the coating: presets, their sources, and resolution.

Every constant carries its source.  Table 1 of Chahine et al. (2016) gives the
Johnson-Cook constants and the shear modulus of polyurea and of the fictitious
"very soft" (VS) material but neither density, bulk modulus, specific heat nor
the viscoelastic constants of eq. 30; those come from Amirkhizi et al. (2006),
the paper's ref. 89, as the issue asks.  VS keeps polyurea's K and density.

What is verified and what is not (checked against the stored reference copies
this project can search; see each block below for the source of every number):

* Table 1 polyurea / VS Johnson-Cook constants and G: transcribed from the
  paper's Table 1 by an earlier session; not re-checked in this pass.
* OFHC copper (Johnson & Cook 1983): A, B, n, C, m, T_m, rho, c checked against
  two stored secondary copies that agree; the 1983 article itself not opened.
* Al 7075-T6 Johnson-Cook A, B, n, C, m: checked against the published abstract
  of Brar et al. 2009 (and corrected, see below); T_m, elastic constants,
  density and specific heat NOT verified.
* Polyurea eq. 30 constants, K and density (Amirkhizi et al. 2006): NOT verified.
  No stored copy of the article, or of a table quoting its constants, could be
  found (searched: the article title, "Amirkhizi Isaacs Nemat-Nasser polyurea
  viscoelastic Prony", "polyurea Prony series relaxation", the numbers below).
  The values (rubbery modulus G_inf = 22.9 MPa, Prony strengths summing to
  about 47.5 G_inf, so G0 ~ 1.1 GPa, dominant relaxation time ~0.46 us, bulk
  modulus ~4.9 GPa, density 1070 kg/m^3) are quoted from memory of that paper
  and must be checked against its Table 1 before quantitative use.  Eq. 30 has
  one exponential, so their four-term Prony series is collapsed to one term
  (G0 = G_inf (1 + sum p_i), tau = the time of the largest term).
* Polyurea specific heat 1.8 kJ/(kg K): a typical value, not from ref. 89 and
  not verified.
"""
from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass
import numpy as np


class MaterialModel(str, enum.Enum):
    """Constitutive law (all on a Hencky / logarithmic-strain elastic core)."""

    ELASTIC = "elastic"  # K, G
    VISCOELASTIC = "viscoelastic"  # G(t) = G_inf + (G0 - G_inf) exp(-t/tau), eq. 30
    JOHNSON_COOK = "johnson_cook"  # J2 plasticity, flow stress eq. 31-32, adiabatic heating


class Preset(str, enum.Enum):
    """Built-in constant sets (PRESETS below; each block gives its sources)."""

    POLYUREA = "polyurea"  # Table 1 + Amirkhizi et al. 2006
    VS = "vs"  # Table 1 "very soft": A, B, G ten times smaller than polyurea
    AL7075 = "al7075"  # Al 7075-T6, Johnson-Cook constants of Brar et al. 2009
    COPPER = "copper"  # OFHC copper, Johnson & Cook 1983
    CUSTOM = "custom"  # every constant from the MaterialConfig fields (options.py)


@dataclass(frozen=True)
class Constants:
    """Resolved constants (SI) handed to the MPM kernels."""

    model: MaterialModel
    density: float
    bulk_modulus: float
    shear_modulus: float  # elastic / Johnson-Cook G; for viscoelastic this is G0
    g0: float
    g_inf: float
    tau: float
    jc_a: float
    jc_b: float
    jc_n: float
    jc_c: float
    jc_m: float
    t_ref: float
    t_melt: float
    ref_strain_rate: float
    rate_ratio_min: float
    specific_heat: float
    taylor_quinney: float
    initial_temperature: float
    failure_plastic_strain: float  # math.inf when off
    failure_strain: float  # math.inf when off

    @property
    def p_wave_speed(self) -> float:
        """c_p = sqrt((K + 4G/3) / rho) with the stiffest (instantaneous) G [m/s]."""
        return math.sqrt((self.bulk_modulus + 4.0 * self.shear_modulus / 3.0) / self.density)

    @property
    def shear_wave_speed(self) -> float:
        return math.sqrt(self.shear_modulus / self.density)

    def relaxation_modulus(self, t):
        """G(t) of eq. 30 [Pa] (t in s, scalar or array)."""
        return self.g_inf + (self.g0 - self.g_inf) * np.exp(-np.asarray(t) / self.tau)


# --- polyurea -------------------------------------------------------------
# Chahine et al. 2016, Table 1 (Johnson-Cook, Versalink polyurea; SHPB fits of refs. 89, 94).
_TABLE1_POLYUREA = dict(jc_a=4.343e5, jc_b=1.447e5, jc_n=0.613, jc_c=1.61, jc_m=1.5,
                        t_ref=298.0, t_melt=750.0, shear_modulus=4.13e7)
# Amirkhizi et al. 2006, Phil. Mag. 86:5847 (paper ref. 89): UNVERIFIED, quoted from memory (module docstring).
_AMIRKHIZI_G_INF = 22.9e6  # rubbery (long-term) shear modulus [Pa]
_AMIRKHIZI_PRONY_SUM = 47.53  # sum of the Prony strengths p_i, in units of G_inf [-]
_AMIRKHIZI = dict(
    density=1070.0,  # [kg/m^3]
    bulk_modulus=4.9e9,  # [Pa] (their K at room temperature, pressure dependence dropped)
    g_inf=_AMIRKHIZI_G_INF,
    g0=_AMIRKHIZI_G_INF * (1.0 + _AMIRKHIZI_PRONY_SUM),  # ~1.11 GPa, glassy limit
    tau=463e-9,  # time of the dominant Prony term [s]
)
# Specific heat of polyurea elastomers ~1.8 kJ/(kg K): a typical data-sheet value, not in ref. 89, unverified.
_POLYUREA_CP = 1800.0

POLYUREA = dict(**_TABLE1_POLYUREA, **_AMIRKHIZI, specific_heat=_POLYUREA_CP)

# "Very soft": Table 1, A, B and G ten times smaller; K, rho, c, eq. 30 constants kept (issue 4).
VS = dict(POLYUREA, jc_a=4.343e4, jc_b=1.447e4, shear_modulus=4.13e6,
          g0=POLYUREA["g0"] / 10.0, g_inf=POLYUREA["g_inf"] / 10.0)

# --- Al 7075-T6 -----------------------------------------------------------
# Johnson-Cook strength constants of Brar, Joshi & Harris 2009, "Constitutive model constants for
# Al7075-T651 and Al7075-T6", AIP Conf. Proc. 1195:945, as printed in the abstract of the talk
# (APS Shock Compression 2009, meetings-archive.aps.org/shock/2009/b5/2, stored pages corpus):
# Al7075-T6: A = 546 MPa, B = 674 MPa, n = 0.72, C = 0.059, m = 1.56 (T651: A = 527, B = 676,
# n = 0.71, C = 0.017, m = 1.61).  Until this check the preset held B = 678 MPa, n = 0.71, C = 0.024,
# a mix typed from memory; corrected here.  The paper's own table was not opened, so T_m and the
# reference rate are not verified: T_m = 893 K (the alloy's solidus region) and eps_dot_0 = 1/s
# (the coating's ref_strain_rate default) are assumptions.  Elastic constants, density and specific
# heat are typical handbook values for 7075-T6 (E = 71.7 GPa, nu = 0.33, rho = 2810 kg/m^3,
# c = 960 J/(kg K)), quoted from memory and not checked against a stored source.
_E, _NU = 71.7e9, 0.33
AL7075 = dict(jc_a=546e6, jc_b=674e6, jc_n=0.72, jc_c=0.059, jc_m=1.56, t_ref=293.0, t_melt=893.0,
              density=2810.0, bulk_modulus=_E / (3 * (1 - 2 * _NU)), shear_modulus=_E / (2 * (1 + _NU)),
              specific_heat=960.0)
AL7075.update(g0=AL7075["shear_modulus"], g_inf=AL7075["shear_modulus"], tau=1.0)

# --- OFHC copper (Taylor-bar reference) ------------------------------------
# Johnson & Cook 1983 (7th Int. Symp. Ballistics, The Hague, 541-547; the paper's ref. 95), OFHC copper:
# A = 90 MPa, B = 292 MPa, n = 0.31, C = 0.025, m = 1.09, T_m = 1356 K, rho = 8960 kg/m^3,
# c = 383 J/(kg K), eps_dot_0 = 1/s.  The article itself was not opened here; every one of these
# values was checked against two stored secondary copies that quote it: a Markdown table of the
# JC constants for Cu (code corpus) and a copper Johnson-Cook flow-stress sheet (scribd,
# "Johnson-Cook Calculator"), which agree value for value.
# Elastic constants (not JC fit constants): K = rho c0^2 with the bulk sound speed c0 = 3940 m/s
# (same stored table: 8960 * 3940^2 = 139 GPa); G = E / (2 (1 + nu)) with E = 124 GPa, nu = 0.34
# from that table (46.3 GPa).  T_R = 294 K is room temperature (the JC fits are at room temperature;
# the Taylor specimens of the comparison were at 295 K).
_E_CU, _NU_CU = 124e9, 0.34
COPPER = dict(jc_a=90e6, jc_b=292e6, jc_n=0.31, jc_c=0.025, jc_m=1.09, t_ref=294.0, t_melt=1356.0,
              density=8960.0, bulk_modulus=8960.0 * 3940.0 ** 2, shear_modulus=_E_CU / (2 * (1 + _NU_CU)),
              specific_heat=383.0)
COPPER.update(g0=COPPER["shear_modulus"], g_inf=COPPER["shear_modulus"], tau=1.0)

PRESETS: dict[Preset, dict[str, float]] = {
    Preset.POLYUREA: POLYUREA, Preset.VS: VS, Preset.AL7075: AL7075, Preset.COPPER: COPPER, Preset.CUSTOM: {},
}

_OPTIONAL_DEFAULTS = dict(jc_a=math.inf, jc_b=0.0, jc_n=1.0, jc_c=0.0, jc_m=1.0, t_ref=293.0, t_melt=1e9,
                          specific_heat=1000.0, g0=None, g_inf=None, tau=1.0)


def resolve(cfg) -> Constants:
    """Merge preset and explicit fields; raise KeyError(name) for a missing constant."""
    base = dict(PRESETS[cfg.preset])
    for f in dataclasses.fields(cfg):
        v = getattr(cfg, f.name)
        if v is not None and f.name in Constants.__dataclass_fields__:
            base[f.name] = v
    for name in ("density", "bulk_modulus"):
        if name not in base:
            raise KeyError(name)
    model = cfg.model
    if model == MaterialModel.VISCOELASTIC:
        for name in ("g0", "g_inf", "tau"):
            if name not in base:
                raise KeyError(name)
        base["shear_modulus"] = base["g0"]
    elif "shear_modulus" not in base:
        raise KeyError("shear_modulus")
    if model == MaterialModel.JOHNSON_COOK:
        for name in ("jc_a", "jc_b", "jc_n", "jc_c", "jc_m", "t_ref", "t_melt"):
            if name not in base:
                raise KeyError(name)
    for k, v in _OPTIONAL_DEFAULTS.items():
        base.setdefault(k, base["shear_modulus"] if v is None else v)
    if model != MaterialModel.JOHNSON_COOK:
        base["jc_a"] = math.inf  # never yields
    t0 = cfg.initial_temperature if cfg.initial_temperature is not None else base["t_ref"]
    return Constants(
        model=model, density=base["density"], bulk_modulus=base["bulk_modulus"],
        shear_modulus=base["shear_modulus"], g0=base["g0"], g_inf=base["g_inf"], tau=base["tau"],
        jc_a=base["jc_a"], jc_b=base["jc_b"], jc_n=base["jc_n"], jc_c=base["jc_c"], jc_m=base["jc_m"],
        t_ref=base["t_ref"], t_melt=base["t_melt"], ref_strain_rate=cfg.ref_strain_rate,
        rate_ratio_min=cfg.rate_ratio_min, specific_heat=base["specific_heat"],
        taylor_quinney=cfg.taylor_quinney, initial_temperature=t0,
        failure_plastic_strain=cfg.failure_plastic_strain or math.inf,
        failure_strain=cfg.failure_strain or math.inf,
    )


def johnson_cook_flow_stress(c: Constants, eps_p, rate, temperature):
    """Eq. 31-32 with the rate bracket clamped (numpy twin of the kernel's function) [Pa]."""
    eps_p = np.maximum(np.asarray(eps_p, dtype=float), 0.0)
    ratio = np.maximum(np.asarray(rate, dtype=float) / c.ref_strain_rate, c.rate_ratio_min)
    t_star = np.clip((np.asarray(temperature, dtype=float) - c.t_ref) / (c.t_melt - c.t_ref), 0.0, 1.0)
    return (c.jc_a + c.jc_b * eps_p ** c.jc_n) * (1.0 + c.jc_c * np.log(ratio)) * (1.0 - t_star ** c.jc_m)


__all__ = ["MaterialModel", "Preset", "Constants", "resolve", "PRESETS", "POLYUREA", "VS", "AL7075", "COPPER",
           "johnson_cook_flow_stress"]
