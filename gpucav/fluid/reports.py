"""Case-specific summary items (FluidConfig.report), computed from the final state."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..materials import Eos
from ..verification import eos_numpy as ref
from ..verification.riemann import State, solve_general, solve_stiffened
from .initial import region_density
from .solver import FluidSolver, advance


def _reference_eos(mc):
    if mc.eos == Eos.TILLOTSON:
        return ref.Tillotson(mc.omega, mc.A, mc.B, mc.C, mc.e0, mc.p0, mc.rho0)
    return ref.StiffenedGas(mc.gamma, mc.p_inf if mc.eos == Eos.STIFFENED_GAS else 0.0)


def riemann_1d(module) -> dict[str, tuple[float, str]]:
    """p_star and u_star averaged over the cells where the exact solution is on the star plateau,
    and the L1 density error relative to the mean exact density, against the exact solution
    of the tube (background state | first layer) from gpucav.verification.riemann."""
    cfg, sv = module.cfg, module.solver
    bg, layer = cfg.initial.background, cfg.initial.layers[0]
    mats = sv.mats
    left = State(region_density(bg, mats), bg.velocity[0], bg.pressure)
    right = State(region_density(layer.state, mats), layer.state.velocity[0], layer.state.pressure)
    el, er = _reference_eos(cfg.materials[bg.material]), _reference_eos(cfg.materials[layer.state.material])
    stiff = all(cfg.materials[m].eos != Eos.TILLOTSON for m in (bg.material, layer.state.material))
    sol = solve_stiffened(left, right, el, er) if stiff else solve_general(left, right, el, er)
    t = module.state.t
    faces = sv.grid.faces[0]
    ex = sol.cell_averages(faces, t, layer.lo)
    pr = module.primitives()
    rho, p, u = pr["rho_mix"][0, 0], pr["p"][0, 0], pr["u"][0, 0, 0]
    l1 = _l1_density(rho, ex)
    plateau = (np.abs(ex["p"] - sol.p_star) < 1e-6 * abs(sol.p_star)) & (np.abs(ex["u"] - sol.u_star) < 1e-6 * (abs(sol.u_star) + 1e-30))
    # stay 3 cells away from the waves bounding the plateau
    core = plateau & np.roll(plateau, 3) & np.roll(plateau, -3)
    out = {"L1_density_error": (l1, "1"),
           "p_star_exact": (sol.p_star, "Pa"), "u_star_exact": (sol.u_star, "m/s")}
    if core.any():
        out["p_star"] = (float(np.mean(p[core])), "Pa")
        out["u_star"] = (float(np.mean(u[core])), "m/s")
    out.update(_grid_convergence(module, sol, layer.lo, l1))
    return out


def _l1_density(rho: np.ndarray, exact: dict[str, np.ndarray]) -> float:
    """Mean |rho - rho_exact| over the cells, relative to the mean exact density (cells weighted equally)."""
    return float(np.mean(np.abs(rho - exact["rho"])) / np.mean(exact["rho"]))


def _grid_convergence(module, sol, x0: float, l1_fine: float) -> dict[str, tuple[float, str]]:
    """Observed order of the L1 density error: the same tube rerun on N/2 and N/4 cells (same stretch,
    time, CFL, precision and device; each run costs 1/4 and 1/16 of the main one in 1D) and the
    least-squares slope of log(L1) against log(N) over the three grids.

    With a shock and a contact in the tube the L1 error of a second-order MUSCL scheme converges at
    order <= 1 (a shock is smeared over a fixed number of cells: order 1; a contact keeps spreading:
    order ~2/3), so ~0.7..1 is the expected value once the coarsest grid is in the asymptotic range.
    Skipped (no items) below 40 cells."""
    cfg, sv, t = module.cfg, module.solver, module.state.t
    n = cfg.axes[0].cells
    if n < 40:
        return {}
    precision = "float64" if sv.np_real == np.float64 else "float32"
    cells, errs = [n], [l1_fine]
    for level in (2, 4):
        coarse = replace(cfg, axes=(replace(cfg.axes[0], cells=n // level),))
        s = FluidSolver(coarse, precision=precision, driving=module.case.driving, device=sv.device)
        advance(s, s.initial_state(), t, module.case.time.cfl)
        ex = sol.cell_averages(s.global_grid.faces[0], t, x0)
        cells.append(n // level)
        errs.append(_l1_density(s.primitives_numpy()["rho_mix"][0, 0], ex))
    slope = np.polyfit(np.log(cells), np.log(errs), 1)[0]
    return {"convergence_order": (float(-slope), "1"),
            "convergence_order_fine_pair": (float(np.log(errs[1] / errs[0]) / np.log(cells[0] / cells[1])), "1"),
            "L1_density_error_half_cells": (errs[1], "1"), "L1_density_error_quarter_cells": (errs[2], "1"),
            "convergence_cells_coarsest": (float(cells[2]), "1")}


def bubble_comparison(series: dict[str, np.ndarray], R0: float, t_min_volume: float) -> dict[str, tuple[float, str]]:
    """The fluid's equivalent radius against the spherical-bubble model's R(t) (both in the sampled series).

    The model's first collapse minimum: its first local minimum after its radius has started to fall (a
    bubble that first grows -- Fig. 18's release -- rises before it falls; its t = 0 is no minimum).
    Window: samples up to that minimum (or the end, when the run holds none) with R >= 0.5 R0 (the part of
    the motion a grid resolves with a few cells per radius).  Reported: the largest |R_eq / R - 1| in the
    window, the same with R_eq normalised by its initial value (removes the volume error of the initial cut
    cells), the smallest R / R0 the window reached, and, if the model's minimum lies inside the run and the
    fluid has a collapse minimum, ``t_min_volume_over_bubble_t_min``: the fluid summary's ``t_min_volume``
    (the smallest gas volume after the volume's peak, gpucav.fluid.collapse.collapse_minimum; NaN when it has
    none, e.g. still growing) over the model's minimum time."""
    t, rq, r = (np.asarray(series[k], dtype=float) for k in ("t", "fluid_R_eq", "R"))
    ok = np.isfinite(t) & np.isfinite(rq) & np.isfinite(r)
    t, rq, r = t[ok], rq[ok], r[ok]
    if len(t) < 3:
        return {}
    d = np.diff(r)
    fallen = np.cumsum(d < 0) > 0  # fallen[j]: the model's radius fell somewhere in steps 0..j
    rising = np.flatnonzero((d > 0) & np.concatenate(([False], fallen[:-1])))
    k_min = int(rising[0]) if rising.size else len(r) - 1  # first collapse minimum of the model (or the end)
    sel = np.zeros(len(r), bool)
    sel[: k_min + 1] = True
    sel &= r >= 0.5 * R0
    out = {"R_eq_vs_bubble_max_rel_error": (float(np.max(np.abs(rq[sel] / r[sel] - 1.0))), "1"),
           "R_eq_vs_bubble_max_rel_error_normalized":
               (float(np.max(np.abs((rq[sel] / rq[0]) / (r[sel] / R0) - 1.0))), "1"),
           "R_eq_vs_bubble_window_R_min_over_R0": (float(r[sel].min() / R0), "1")}
    if rising.size and np.isfinite(t_min_volume):
        out["t_min_volume_over_bubble_t_min"] = (float(t_min_volume / t[k_min]), "1")
    return out
