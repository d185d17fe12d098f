"""Dispersion and attenuation of a bubbly liquid of two-way nuclei against linear theory (issue 11).

A weak tone (``amplitude`` Pa at frequency f, sin^2-ramped over ``ramp`` periods, 6) enters through the far-field
face x_lo of a thin 3D channel and runs into a layer of R0 = 10 um nuclei at void fraction ``alpha`` (1e-4).
The layer is a regular lattice of spacing s = (4/3 pi R0^3 / alpha)^(1/3) (347 um): one column of nuclei along
the channel axis, a channel s x s with symmetry planes on its four sides (the mirror images fill the cubic
lattice), dx = s / ``cells`` so that one lattice period is exactly ``cells`` cells.  Each nucleus spreads over its
own lattice cell (sigma = s / 2, stencil +-cells/2: a Gaussian cut at 1 sigma, renormalised), so the deposited
void fraction is nearly uniform (a continuum, as the theory assumes; the bubbles are also point-like there:
lambda / s >= 4.6 at the highest frequency here).

Measured: p(x, t) averaged over the channel cross-section and over one lattice period along x, its complex
amplitude at f by a lock-in over ``periods`` (8) whole periods, ``settle`` (2) periods after the ramp has reached
the end of the fit range and before anything reflected at x_hi is back; a straight-line fit of phase and
log-amplitude along the fit range (``fit`` = 3 wavelengths, starting 0.75 wavelength into the layer) gives Re k
and Im k.  (The first version ramped over 2 periods, locked in over 3 and fitted one wavelength: the bubbles'
ringing from the tone's onset was still in the window and the local log-amplitude slope swung between -2 and
-30 1/m along the layer at 2.5 f0, so the fitted attenuation was 17 1/m where the clean measurement gives 25.)
The fluid runs with the MC limiter (``--limiter``): the grid attenuates the tone in plain water by 7.75 1/m at
2.5 f0 and 6 cells (van Leer: 12.9), 2.32 at 9 cells (dx^3); in the bubbly layer the grid's share is smaller
(~2.3 1/m at 6 cells, from the refinement), so ``--water`` rows (the same run without nuclei) bound it from above
and are not subtracted.

Theory: Commander & Prosperetti (1989) with the model's damping mechanisms (viscous and acoustic radiation, the
R/c terms of eq. 15; no thermal damping: polytropic k = 1.4), gpucav.nuclei.reports.bubbly_wavenumber, column
``CP``; and the same with the fraction of the radiation damping that the two-way nuclei keep net (``kept``,
reports.self_correction_radiation: the lagged self-correction's one-pole filter removes, besides the
incompressible self-field, part of the bubble's own radiation reaction; 0.59 at 2.5 f0 with correction_lag 1,
1 with correction_lag 0 or self_correction false), column ``model``: that is the like-for-like comparison.

    python tools/nuclei_dispersion.py [--ratios 0.35,0.5,2.5,3,4] [--alpha 1e-4] [--cells 0] [--jobs 2]
           [--out nuclei_dispersion.json] [--plot docs/img/nuclei_dispersion_cpu.png] [--water]
           [--nuclei correction_lag=0] [--ramp 6 --periods 8 --settle 2 --fit 3 --cfl 0.3 --limiter mc]

The issue's bound: phase speed within 5 % of the theory for f / f0 <= 0.5 and >= 2.5 (outside the stop band,
where the wave is evanescent).  Numbers and run times: the module's ``main`` prints a table; the measured
attenuation against both theories is in tests/test_nuclei_dispersion.py and the README.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  Limiter, MaterialConfig, RegionState, TimeScheme)
from gpucav.materials import density_from_pressure
from gpucav.nuclei.options import NucleiConfig, SeedRegion, SizeConfig, SizeDistribution
from gpucav.nuclei.reports import bubbly_wavenumber, natural_frequency, self_correction_radiation

R0 = 10e-6  # [m]
P0 = 1.0e5  # [Pa]
K = 1.4  # polytropic exponent of the nuclei [-]
BUFFER = 8  # cells of pure water between the far-field face and the layer


@dataclass
class Setup:
    """Geometry and timing of one run (from the theory's wavenumber: sizing only)."""

    f: float  # [Hz]
    dx: float  # [m]
    s: float  # lattice spacing [m]
    x_layer: float  # start of the layer [m]
    fit: tuple[float, float]  # fit range along x [m]
    window: tuple[float, float]  # lock-in time window [s]
    samples_per_period: int
    k_theory: complex  # [1/m]


def liquid_props(lq: LiquidConfig) -> dict[str, float]:
    """The fluid's water at P0 (Tillotson: density and sound speed there) and the nuclei's liquid."""
    mat = MaterialConfig(name="water").resolve()
    rho_l = density_from_pressure(mat, P0)
    c_l = float(np.sqrt(mat.sound_speed_squared_rp(rho_l, P0)))
    return {"rho_l": float(rho_l), "c_l": c_l, "rho_b": lq.density, "c_b": lq.sound_speed, "mu": lq.viscosity,
            "sigma": lq.surface_tension}


def theory(f, alpha: float, lq: LiquidConfig, exact: bool = False, radiation=1.0):
    pg0 = P0 + 2.0 * lq.surface_tension / R0 - lq.vapor_pressure
    return bubbly_wavenumber(2.0 * np.pi * np.asarray(f, float), alpha, R0, pg0, k=K, exact=exact, radiation=radiation,
                             **liquid_props(lq))


def radiation_kept(f, nuclei: NucleiConfig | None, dx: float, lq: LiquidConfig):
    """The fraction of eq. 15's radiation damping the two-way nuclei keep net (reports.self_correction_radiation)
    with this run's kernel width sigma = kernel_width dx (R << dx here) and correction settings."""
    if nuclei is None:
        return 1.0
    on = bool(nuclei.self_correction and nuclei.two_way)
    return float(self_correction_radiation(2.0 * np.pi * f, nuclei.kernel_width * dx, lq.sound_speed,
                                           nuclei.correction_lag, on))


def f0_of(lq: LiquidConfig) -> float:
    pg0 = P0 + 2.0 * lq.surface_tension / R0 - lq.vapor_pressure
    return natural_frequency(R0, pg0, lq.density, lq.surface_tension, K)


def build(ratio: float, alpha: float = 1e-4, cells: int = 0, amplitude: float = 500.0, ramp: int = 6,
          periods: int = 8, bubbles: bool = True, fit_wavelengths: float = 3.0,
          nuclei_options: dict | None = None, fluid_options: dict | None = None, cfl: float = 0.3,
          settle: float = 2.0, limiter: str = "mc") -> tuple[Case, Setup]:
    """The Case and the Setup of one frequency f = ratio * f0 (``cells`` 0: 4 across below f0, 6 above);
    ``limiter``: the fluid's (MC, the least dissipative there: the grid's own attenuation of the tone in water is
    about half van Leer's); ``fluid_options``: other FluidConfig fields; ``settle``: periods waited after the ramp."""
    cells = cells or (4 if ratio < 1.0 else 6)
    lq = LiquidConfig()
    f = ratio * f0_of(lq)
    om = 2.0 * math.pi * f
    props = liquid_props(lq)
    c_l = props["c_l"]
    kth = complex(theory(f, alpha, lq))
    c_p = om / kth.real
    dk = complex(theory(f * 1.001, alpha, lq)).real - kth.real
    c_g = min(2.0 * math.pi * f * 0.001 / dk, c_l) if dk > 0 else c_l
    lam = c_p / f
    s = (4.0 / 3.0 * math.pi * R0**3 / alpha) ** (1.0 / 3.0)
    dx = s / int(cells)
    T = 1.0 / f
    x_layer = BUFFER * dx
    x_a = x_layer + max(0.75 * lam, 3.0 * s)
    x_b = x_a + max(fit_wavelengths * lam, 4.0 * s)
    t_buf = BUFFER * dx / c_l
    t_a = t_buf + (x_b - x_layer) / c_g + (ramp + settle) * T
    t_b = t_a + periods * T
    c_fast = 1.05 * max(c_l, c_p)
    x_end = 0.5 * (c_fast * (t_b - t_buf) + x_layer + x_b) + 2.0 * s
    n_axial = math.ceil((x_end - x_layer) / s)
    nx = BUFFER + n_axial * int(cells)
    Lx = nx * dx
    m = int(cells)
    sym = Boundary.SYMMETRY
    fluid = FluidConfig(
        geometry=Geometry.THREE_D, materials=(MaterialConfig(name="water"),),
        axes=(AxisConfig(0.0, Lx, nx), AxisConfig(0.0, s, m), AxisConfig(0.0, s, m)), time_scheme=TimeScheme.SSP_RK2,
        boundaries=BoundaryConfig(x_lo=Boundary.FAR_FIELD, x_hi=Boundary.EXTRAPOLATION, y_lo=sym, y_hi=sym, z_lo=sym,
                                  z_hi=sym),
        initial=InitialConfig(background=RegionState(0, P0)), limiter=Limiter(limiter), **(fluid_options or {}))
    nuclei = None
    if bubbles:
        region = SeedRegion(lo=(x_layer, 0.0, 0.0), hi=(x_layer + n_axial * s, s, s), lattice=(n_axial, 1, 1),
                            size=SizeConfig(distribution=SizeDistribution.MONODISPERSE, R_median=R0, R_min=0.5 * R0,
                                            R_max=2 * R0))
        nuclei = NucleiConfig(regions=(region,), equilibrium_pressure=P0, gravity=(0.0, 0.0, 0.0),
                              kernel_width=0.5 * m, max_stencil=max(1, m // 2), polytropic_k=K,
                              **(nuclei_options or {}))
    # a sin^2-ramped tone, tabulated at 64 points per period (linear in between)
    tt = np.arange(0.0, t_b + T, T / 64.0)
    env = np.where(tt < ramp * T, np.sin(0.5 * np.pi * tt / (ramp * T)) ** 2, 1.0)
    pp = P0 + amplitude * env * np.sin(om * tt)
    drive = DrivingPressure(kind=DriveKind.TABLE, p0=P0, table_t=tuple(float(v) for v in tt),
                            table_p=tuple(float(v) for v in pp))
    case = Case(name="nuclei_dispersion", description=f"tone at {ratio:g} f0 into a bubbly layer, alpha {alpha:g}",
                time=TimeConfig(t_end=t_b, cfl=float(cfl)), output=OutputConfig(samples=2, checkpoints=0, plots=False),
                liquid=lq, driving=drive, fluid=fluid, nuclei=nuclei)
    spp = 24
    return case, Setup(f, dx, s, x_layer, (x_a, x_b), (t_a, t_b), spp, kth)


def measure(case: Case, st: Setup, device: str = "cpu") -> dict[str, float]:
    """Run the case and fit k from the lock-in amplitudes along the fit range."""
    from gpucav.device import select  # noqa: PLC0415  (heavy: Warp)
    from gpucav.simulation import build_simulation  # noqa: PLC0415

    t0 = time.time()
    sim = build_simulation(case, select(device))
    ta, tb = st.window
    T = 1.0 / st.f
    nper = round((tb - ta) / T)
    times = ta + np.arange(nper * st.samples_per_period) * T / st.samples_per_period
    acc = None
    for t in times:
        sim.advance(float(t))
        line = sim.fluid.primitives()["p"].mean(axis=(0, 1)) - P0  # (nx,): cross-section average
        term = line * np.exp(-2j * np.pi * st.f * t)
        acc = term if acc is None else acc + term
    P = 2.0 * acc / len(times)
    m = round(st.s / st.dx)
    Pm = np.convolve(P, np.ones(m) / m, mode="same")  # one lattice period along x
    nx = len(P)
    x = (np.arange(nx) + 0.5) * st.dx
    sel = (x >= st.fit[0]) & (x <= st.fit[1])
    phase = np.unwrap(np.angle(Pm[sel]))
    kr = -np.polyfit(x[sel], phase, 1)[0]
    ki = np.polyfit(x[sel], np.log(np.abs(Pm[sel])), 1)[0]
    return {"f": st.f, "k_real": float(kr), "k_imag": float(ki), "phase_speed": 2 * np.pi * st.f / kr,
            "steps": sim.step_count, "cells": int(np.prod(sim.fluid.solver.grid.cells)), "seconds": time.time() - t0,
            "fit_range": list(st.fit), "window": list(st.window),
            "profile": {"x": x.tolist(), "amplitude": np.abs(Pm).tolist(), "phase": np.angle(Pm).tolist()}}


def run_point(ratio: float, alpha: float, cells: int, bubbles: bool, nuclei_options: dict | None = None,
              build_options: dict | None = None) -> dict:
    case, st = build(ratio, alpha=alpha, cells=cells, bubbles=bubbles, nuclei_options=nuclei_options,
                     **(build_options or {}))
    row = {"ratio": ratio, "alpha": alpha if bubbles else 0.0, "cells_across": cells, "dx": st.dx}
    row.update(measure(case, st))
    lq = LiquidConfig()
    kt = complex(theory(st.f, alpha if bubbles else 0.0, lq)) if bubbles else 2 * np.pi * st.f / liquid_props(lq)["c_l"]
    row["theory_phase_speed"] = float(2 * np.pi * st.f / complex(kt).real)
    row["theory_k_imag"] = float(complex(kt).imag)  # Commander & Prosperetti, all of eq. 15's radiation damping
    frac = radiation_kept(st.f, case.nuclei, st.dx, lq)
    row["radiation_kept"] = frac
    row["model_k_imag"] = float(complex(theory(st.f, alpha, lq, radiation=frac)).imag) if bubbles else row["theory_k_imag"]
    row["phase_speed_error"] = row["phase_speed"] / row["theory_phase_speed"] - 1.0
    return row


def plot(rows: list[dict], alpha: float, path: str) -> None:
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    lq = LiquidConfig()
    f0 = f0_of(lq)
    r = np.concatenate([np.linspace(0.05, 0.999, 300), np.linspace(1.001, 5.0, 600)])
    kt = theory(r * f0, alpha, lq)
    c_l = liquid_props(lq)["c_l"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(r, 2 * np.pi * r * f0 / kt.real, "k-", lw=1, label="Commander & Prosperetti (model damping)")
    ax[0].axhline(c_l, color="0.6", lw=0.8, ls=":", label="water")
    ax[1].semilogy(r, -kt.imag, "k-", lw=1, label="CP, all of eq. 15's radiation damping")
    s = (4.0 / 3.0 * math.pi * R0**3 / alpha) ** (1.0 / 3.0)  # sigma = s / 2 at every cells-across (build)
    kept = self_correction_radiation(2.0 * np.pi * r * f0, 0.5 * s, lq.sound_speed, NucleiConfig().correction_lag)
    ax[1].semilogy(r, -theory(r * f0, alpha, lq, radiation=kept).imag, "k--", lw=1,
                   label="CP, the radiation damping the nuclei keep (lag 1)")
    b = [q for q in rows if q["alpha"] > 0]
    ax[0].plot([q["ratio"] for q in b], [q["phase_speed"] for q in b], "o", color="C0", label="nuclei, two-way (CPU)")
    ax[1].semilogy([q["ratio"] for q in b], [-q["k_imag"] for q in b], "o", color="C0")
    w = [q for q in rows if q["alpha"] == 0]
    if w:
        ax[1].semilogy([q["ratio"] for q in w], [-q["k_imag"] for q in w], "x", color="C3", label="grid, water only")
    ax[1].legend(fontsize=8)
    ax[0].set_ylim(0, 2500)
    ax[0].set_xlabel("f / f0")
    ax[0].set_ylabel("phase speed [m/s]")
    ax[1].set_xlabel("f / f0")
    ax[1].set_ylabel("attenuation -Im k [1/m]")
    ax[0].legend(fontsize=8)
    fig.suptitle(f"bubbly liquid, alpha = {alpha:g}, R0 = 10 um, f0 = {f0 / 1e3:.0f} kHz")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ratios", default="0.35,0.5,2.5,3,4")
    ap.add_argument("--alpha", type=float, default=1e-4)
    ap.add_argument("--cells", type=int, default=0, help="cells across the channel (0: 4 below f0, 6 above)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--water", action="store_true", help="also run every point without nuclei")
    ap.add_argument("--out", default="nuclei_dispersion.json")
    ap.add_argument("--plot", default="")
    ap.add_argument("--nuclei", action="append", default=[], metavar="FIELD=VALUE",
                    help="NucleiConfig field for the bubbly runs (self_correction=false, correction_lag=1.77, ...)")
    ap.add_argument("--ramp", type=int, default=6, help="sin^2 ramp of the tone [periods]")
    ap.add_argument("--periods", type=int, default=8, help="lock-in window [periods]")
    ap.add_argument("--settle", type=float, default=2.0, help="wait after the ramp before the window [periods]")
    ap.add_argument("--fit", type=float, default=3.0, help="fit range [wavelengths]")
    ap.add_argument("--cfl", type=float, default=0.3)
    ap.add_argument("--limiter", default="mc", help="fluid limiter (mc: the least dissipative of the fluid's)")
    a = ap.parse_args()
    ratios = [float(v) for v in a.ratios.split(",")]
    opts = {}
    for item in a.nuclei:
        key, val = item.split("=", 1)
        opts[key] = {"true": True, "false": False}.get(val.lower(), None)
        if opts[key] is None:
            opts[key] = float(val)
    bopt = {"ramp": a.ramp, "periods": a.periods, "fit_wavelengths": a.fit, "settle": a.settle, "cfl": a.cfl}
    bopt["limiter"] = a.limiter
    jobs = [(r, a.alpha, a.cells, True) for r in ratios] + ([(r, a.alpha, a.cells, False) for r in ratios] if a.water else [])
    with ProcessPoolExecutor(max_workers=a.jobs) as ex:
        rows = list(ex.map(run_point, *zip(*jobs), [opts] * len(jobs), [bopt] * len(jobs)))
    print(f"{'f/f0':>5} {'alpha':>7} {'c_meas':>8} {'c_theory':>8} {'err':>7} {'-Im k':>8} {'CP':>8} {'kept':>5} "
          f"{'model':>8} {'steps':>6} {'s':>5}")
    for q in rows:
        print(f"{q['ratio']:5.2f} {q['alpha']:7.0e} {q['phase_speed']:8.1f} {q['theory_phase_speed']:8.1f} "
              f"{100 * q['phase_speed_error']:+6.2f}% {-q['k_imag']:8.2f} {-q['theory_k_imag']:8.2f} "
              f"{q['radiation_kept']:5.2f} {-q['model_k_imag']:8.2f} {q['steps']:6d} {q['seconds']:5.0f}")
    with open(a.out, "w") as fh:
        json.dump(rows, fh, indent=1)
    if a.plot:
        plot(rows, a.alpha, a.plot)


if __name__ == "__main__":
    main()
