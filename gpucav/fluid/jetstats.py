"""Jet statistics of a nozzle run (FluidConfig.report = 'jet'), from the mean velocity field.

The field is the mean over the output samples after ``probes.average_after`` (else the final field).  x is
the distance from the nozzle face along the jet axis, r the distance from the jet axis (3D: the mean of the
four half-lines +-x, +-y through the orifice centre), n the distance from the mapped wall.

* averaging window: jet_mean_samples samples from the first at or after average_after to t_end, split at its
  midpoint jet_mean_split_t [s] (gpucav/fluid/adapter.py, FluidModule.mean_split_time): the
  jet_mean_samples_half2 samples at or after it form the second half, the rest the first;
  jet_mean_halves_known = 0 after a restart whose checkpoint cannot split them (written before the split
  existed, or t_end moved after the second half began);
* centreline u_c(x) / V0 at whole x / D, the potential-core length (u_c = 0.95 V0);
* free jet (no wall, x / D = 8-12 inside the domain): decay constant B of V0 / u_c = (x - x0) / (B D) and
  spreading rate S = d r_half / dx; round-jet values: B = 5.8, S = 0.094 (Hussein, Capp & George, JFM 258,
  1994), B = 6.06, S = 0.096 (Panchapakesan & Lumley, JFM 246, 1993);
* wall jet at r / D = 2, 3, ...: the peak radial velocity u_m / V0, its height n_m and the outer
  half-velocity height n_half (wall_jet_um_rKD, _nm_, _nhalf_); the steadiness of each station,
  wall_jet_um_half_change_rKD = (u_m(second half) - u_m(first half)) / u_m (NaN where a half is missing); a
  station is settled when |change| <= SETTLED_TOL (5 %, reasons at the constant) and both halves' u_m >=
  UM_REACHED V0 (0.05: reached by the wall jet), wall_jet_settled_count of them;
* exponents of u_m ~ r^a and n_half ~ r^b (wall_jet_um_exponent, wall_jet_nhalf_exponent) fitted over the
  settled stations with 3 <= r / D <= 7 (inside the domain and >= 2 D from its side boundary),
  wall_jet_fit_count of them; NaN (and a log line saying why) with fewer than 3 -- a front that has not passed
  7 D, a window too short for its turbulence, or halves unknown give no exponent rather than a wrong one.
  Beside potential-flow thinning (a = 0, b = -1: a sheet spreading at constant speed) and
  Glauert's (JFM 1, 1956) radial wall jet: laminar a = -3/2, b = 5/4; turbulent, measured a ~ -1.1,
  b ~ 0.9 (Poreh, Tsuei & Cermak, J. Appl. Mech. 34, 1967);
* wall shear and pressure at r = 2 D (final, RMS and peak maps).
"""
from __future__ import annotations

import logging
import math

import numpy as np

from ..io.plots import figure, save_figure
from ..materials import density_from_pressure
from .options import SIDES, Boundary

__all__ = ["jet_report", "jet_geometry", "mean_velocity", "half_means", "station_settled"]

log = logging.getLogger(__name__)

#: The wall-jet power laws are fitted over FIT_R_MIN <= r / D <= FIT_R_MAX (and >= 2 D from the side boundary),
#: over the settled stations only, and only where there are at least FIT_MIN_STATIONS of them (two points always
#: fit a line; three leave one degree of freedom).
FIT_R_MIN, FIT_R_MAX, FIT_MIN_STATIONS = 3.0, 7.0, 3
#: A station is settled when u_m of the averaging window's two halves differ by at most SETTLED_TOL of the
#: whole window's u_m.  Why 5 %: (1) the fit -- a 5 % error of u_m at one station moves the least-squares slope
#: of ln u_m on ln r by at most ~0.05 over the five stations 3..7 D and ~0.1 over three (3..5 D), a quarter of the
#: 0.4 that separates Glauert's laminar -3/2 from the measured turbulent ~-1.1, so a fit over settled stations
#: can tell them (and potential flow's 0) apart; (2) statistics -- for two independent halves the whole window's
#: mean has a standard error of about half their difference, so 5 % bounds it near 2.5 %.  A window too short
#: for the turbulence (a half-window mean whose own fluctuation exceeds 5 %) fails the test: then the run does
#: not support an exponent, which is what the summary should say.  A front still arriving changes u_m by far
#: more (it rises from ~0 in the first half).  Not tuned to any run.
SETTLED_TOL = 0.05
#: ... and both halves' u_m must reach UM_REACHED V0: a station the wall jet never reached has u_m ~ 0 in both
#: halves, and the ratio of two small numbers is no steadiness test.  0.05 V0 is about a third of the u_m that a
#: wall jet decaying like r^-1.1 (turbulent) or r^-1.5 (laminar) from this code's 0.6-0.9 V0 at 2 D carries at
#: 7 D (0.09-0.23 V0).
UM_REACHED = 0.05


def jet_geometry(module) -> dict:
    """Nozzle axis and side, orifice centre, D, V0 and the wall side (None for a free jet)."""
    cfg = module.cfg
    b = cfg.boundaries
    side = next(s for s in SIDES[: 2 * cfg.dim] if b.kind(s) == Boundary.NOZZLE)
    ax, hi = divmod(SIDES.index(side), 2)
    g = module.solver.grid
    c = [float(v) for v in b.nozzle.center] + [0.0, 0.0]
    return {"axis": ax, "hi": hi, "face": float(g.faces[ax][-1 if hi else 0]), "center": c[:2],
            "D": 2.0 * b.inflow_radius, "V0": abs(b.inflow_speed),
            "wall": module.shear.side if module.shear is not None else None}


def mean_velocity(module) -> np.ndarray:
    if module.mean_u is not None and module.mean_count > 0:
        return module.mean_u / module.mean_count
    return module.primitives()["u"]


def half_means(module) -> tuple[tuple[np.ndarray, np.ndarray] | None, str]:
    """The mean velocity of the averaging window's first and second halves (gpucav/fluid/adapter.py: samples
    before / from mean_split_time()), or None and why not."""
    n, n2 = module.mean_count, module.mean_count2
    if module.mean_u is None or n == 0:
        return None, "no averaged samples (the run ended before probes.average_after): the final field, steadiness unknown"
    if not module.mean_halves_known:
        return None, "the halves of the averaging window are unknown (restarted from a checkpoint that cannot split them)"
    if n2 == 0 or n2 >= n:
        return None, f"one half of the averaging window holds no sample ({n - n2} + {n2} samples)"
    return ((module.mean_u - module.mean_u2) / (n - n2), module.mean_u2 / n2), ""


def station_settled(um1: float, um2: float, um: float, V0: float) -> tuple[float, bool]:
    """A wall-jet station's half-window change (u_m(half 2) - u_m(half 1)) / u_m (NaN where a half is missing
    or u_m <= 0) and whether it is settled: |change| <= SETTLED_TOL and both halves' u_m >= UM_REACHED V0."""
    rel = (um2 - um1) / um if um > 0.0 and math.isfinite(um1) and math.isfinite(um2) else math.nan
    ok = bool(math.isfinite(rel) and abs(rel) <= SETTLED_TOL and min(um1, um2) >= UM_REACHED * V0)
    return rel, ok


def _radial_lines(module, geo, u: np.ndarray):
    """(r, x, u_x(along jet, x-by-r), u_r(x-by-r)): axial and radial velocity on the radial half-lines."""
    g = module.solver.grid
    ax = geo["axis"]
    x = np.abs(g.centers(ax) - geo["face"])
    sgn = -1.0 if geo["hi"] else 1.0  # +along the jet
    if g.dim == 2:  # r-z: axis 0 is r
        r = g.centers(0)
        ua = sgn * u[1][0].T  # (r, x) -> transpose to (x, r) below
        return r, x, ua.T, u[0][0]
    others = [a for a in range(3) if a != ax]
    cs = [g.centers(a) for a in others]
    i0 = [int(np.argmin(np.abs(cs[k] - geo["center"][k]))) for k in range(2)]
    lines_a, lines_r, rr = [], [], None
    for k in range(2):  # along transverse axis others[k], the other one at the centre
        coord = cs[k] - geo["center"][k]
        for direction in (1, -1):
            sel = np.where(direction * coord > 0)[0]
            sel = sel[np.argsort(direction * coord[sel])]
            r = direction * coord[sel]
            idx = [slice(None)] * 3
            idx[2 - ax] = slice(None)
            idx[2 - others[k]] = sel
            idx[2 - others[1 - k]] = i0[1 - k]
            ua = sgn * u[ax][tuple(idx)]
            ur = direction * u[others[k]][tuple(idx)]
            # storage (k, j, i): bring to (x, r)
            if 2 - ax > 2 - others[k]:
                ua, ur = ua.T, ur.T
            n = len(r) if rr is None else min(len(r), len(rr))
            rr = r[:n] if rr is None else rr[:n]
            lines_a.append(ua[:, :n])
            lines_r.append(ur[:, :n])
    n = len(rr)
    return rr, x, np.mean([a[:, :n] for a in lines_a], axis=0), np.mean([b[:, :n] for b in lines_r], axis=0)


def _half_width(r, prof, uc):
    """Smallest r beyond the maximum where prof drops below uc / 2 (linear interpolation), NaN if none."""
    k = np.where(prof < 0.5 * uc)[0]
    if k.size == 0 or k[0] == 0:
        return math.nan
    j = k[0]
    return float(np.interp(0.5 * uc, [prof[j], prof[j - 1]], [r[j], r[j - 1]]))


def _fit_power(x, y, min_points: int = FIT_MIN_STATIONS):
    ok = np.isfinite(y) & (y > 0)
    if ok.sum() < min_points:
        return math.nan
    return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0])


def _liquid_sound_speed(case, p: float) -> float:
    """The jet liquid's sound speed (the inflow state's material) at rest at pressure ``p`` [m/s]."""
    st = case.fluid.boundaries.inflow_state
    m = case.fluid.materials[st.material].resolve()
    rho = density_from_pressure(m, p)
    return math.sqrt(max(float(m.sound_speed_squared_rp(rho, p)), 0.0))


def jet_report(module, log_fit: bool = True) -> dict[str, tuple[float, str]]:
    """The report's summary items (module docstring); ``log_fit``: log why the wall-jet exponents are NaN."""
    geo = jet_geometry(module)
    D, V0 = geo["D"], geo["V0"]
    case = module.case
    out: dict[str, tuple[float, str]] = {}
    rho = float(case.liquid.density)
    p_amb = float(case.driving.p0)
    out["jet_D"] = (D, "m")
    out["jet_V0"] = (V0, "m/s")
    out["jet_Re"] = (rho * V0 * D / max(case.fluid.materials[0].viscosity, 1e-30), "1")
    out["jet_sigma"] = ((p_amb - case.liquid.vapor_pressure) / (0.5 * rho * V0 * V0), "1")
    out["jet_mach"] = (V0 / _liquid_sound_speed(case, p_amb), "1")
    out["jet_theta_over_D"] = (case.fluid.boundaries.nozzle.theta / D, "1")
    out["jet_mean_samples"] = (float(module.mean_count), "1")
    out["jet_mean_samples_half2"] = (float(module.mean_count2), "1")  # of them, at or after the split time
    out["jet_mean_split_t"] = (module.mean_split_time(), "s")
    out["jet_mean_halves_known"] = (float(module.mean_halves_known), "1")
    u = mean_velocity(module)
    r, x, ua, ur = _radial_lines(module, geo, u)
    uc = ua[:, 0]
    xd = x / D
    for n in range(1, int(xd.max()) + 1):
        if n <= xd.max() - 0.25:
            out[f"jet_uc_x{n}D"] = (float(np.interp(n, xd, uc)) / V0, "1")
    below = np.where(uc < 0.95 * V0)[0]
    if below.size and below[0] > 0:
        j = below[0]
        out["jet_potential_core_D"] = (float(np.interp(0.95 * V0, [uc[j], uc[j - 1]], [xd[j], xd[j - 1]])), "1")
    wall = geo["wall"]
    if wall is None:
        sel = (xd >= 8.0) & (xd <= 12.0)
        if sel.sum() >= 3:
            inv = V0 / uc[sel]
            out["jet_decay_B"] = (float(1.0 / np.polyfit(xd[sel], inv, 1)[0]), "1")
            bh = np.array([_half_width(r, ua[i], uc[i]) for i in np.where(sel)[0]])
            ok = np.isfinite(bh)
            if ok.sum() >= 3:
                out["jet_spreading_S"] = (float(np.polyfit(x[sel][ok], bh[ok], 1)[0]), "1")
        return out
    # wall jet: radial velocity profiles along the wall normal (n from the wall, increasing)
    n_wall = x.max() + 0.5 * (x[-1] - x[-2]) - x  # distance from the wall = standoff - x (cell centres)
    order = np.argsort(n_wall)
    nn = n_wall[order]
    rd = r / D
    halves, why_halves = half_means(module)
    ur_h = [_radial_lines(module, geo, uh)[3] for uh in halves] if halves is not None else None
    um, nh, change = [], [], []
    for k in range(2, int(rd.max() - 0.25) + 1):
        i = int(np.argmin(np.abs(rd - k)))
        prof = ur[order, i]
        j = int(np.argmax(prof))
        um_k = float(prof[j])
        tail = np.where(prof[j:] < 0.5 * um_k)[0]
        nh_k = math.nan
        if tail.size:
            t = j + tail[0]
            nh_k = float(np.interp(0.5 * um_k, [prof[t], prof[t - 1]], [nn[t], nn[t - 1]]))
        out[f"wall_jet_um_r{k}D"] = (um_k / V0, "1")
        out[f"wall_jet_nm_r{k}D"] = (float(nn[j]) / D, "1")
        out[f"wall_jet_nhalf_r{k}D"] = (nh_k / D, "1")
        um.append((k, um_k))
        nh.append((k, nh_k))
        if ur_h is not None:
            change.append((k, float(np.max(ur_h[0][order, i])), float(np.max(ur_h[1][order, i])), um_k))
        else:
            change.append((k, math.nan, math.nan, um_k))
    settled = {}
    for k, um1, um2, um_k in change:
        rel, ok = station_settled(um1, um2, um_k, V0)
        out[f"wall_jet_um_half_change_r{k}D"] = (rel, "1")
        settled[k] = ok
    out["wall_jet_settled_count"] = (float(sum(settled.values())), "1")
    hw = float(r.max() + 0.5 * (r[-1] - r[-2])) / D  # the side boundary's distance [D]
    r_hi = min(FIT_R_MAX, hw - 2.0) + 1e-9  # (1e-9: hw is the side's distance up to round-off)
    in_range = [k for k, _ in um if FIT_R_MIN <= k <= r_hi]
    fit = [(k, a, b) for (k, a), (_k, b) in zip(um, nh) if k in in_range and settled[k]]
    out["wall_jet_fit_count"] = (float(len(fit)), "1")
    a_um = a_nh = math.nan
    if len(fit) >= FIT_MIN_STATIONS:
        kk = np.array([f[0] for f in fit], float)
        a_um = _fit_power(kk, np.array([f[1] for f in fit]))
        a_nh = _fit_power(kk, np.array([f[2] for f in fit]))
    elif log_fit:
        why = why_halves or ("stations not settled (|u_m(half 2) - u_m(half 1)| > %g of u_m, or u_m < %g V0): r / D = %s"
                             % (SETTLED_TOL, UM_REACHED, ", ".join(str(k) for k in in_range if not settled[k]) or "-"))
        log.warning("jet: wall-jet exponents not fitted (NaN): %d settled station(s) in %g <= r / D <= %g, %d needed; %s",
                    len(fit), FIT_R_MIN, min(FIT_R_MAX, hw - 2.0), FIT_MIN_STATIONS, why)
    out["wall_jet_um_exponent"] = (a_um, "1")
    out["wall_jet_nhalf_exponent"] = (a_nh, "1")
    if module.shear is not None:
        m = module.shear.maps()
        cw = module.shear.coords
        if len(cw) == 1:
            i = int(np.argmin(np.abs(cw[0] - 2.0 * D)))
            pick = (lambda a: a[i])
        else:
            i0 = int(np.argmin(np.abs(cw[0] - geo["center"][0] - 2.0 * D)))
            j0 = int(np.argmin(np.abs(cw[1] - geo["center"][1])))
            pick = (lambda a: a[j0, i0])
        out["wall_shear_r2D"] = (float(pick(m["abs"])), "Pa")
        out["wall_shear_rms_r2D"] = (float(pick(m["rms"])), "Pa")
        out["wall_shear_peak_r2D"] = (float(pick(m["peak"])), "Pa")
        out["wall_shear_over_dynamic_r2D"] = (float(pick(m["rms"])) / (0.5 * rho * V0 * V0), "1")
    return out


def wall_history_row(module) -> np.ndarray | None:
    """The wall-shear map along the wall's first transverse axis through the orifice centre (for fig. 10)."""
    if module.shear is None:
        return None
    m = module.shear.tau[0].numpy()
    if len(module.shear.coords) == 1:
        return m[0].copy()
    geo = jet_geometry(module)
    j0 = int(np.argmin(np.abs(module.shear.coords[1] - geo["center"][1])))
    return m[j0].copy()


def jet_plots(module, out_dir, series: dict[str, np.ndarray]) -> list:
    """Fig. 8: mean axial velocity / V0 and final vorticity on the (r or x, z) plane through the jet axis;
    fig. 9: wall-jet profiles and u_m, n_half against r; fig. 10: wall shear tau_w(r, t) as a space-time image
    and the shear and near-wall radial velocity at r = 2 D against time."""
    geo = jet_geometry(module)
    D, V0 = geo["D"], geo["V0"]
    g = module.solver.grid
    out = []
    u = mean_velocity(module)
    fin = module.primitives()["u"]
    ax = geo["axis"]
    if g.dim == 2:
        xr, xz = g.faces[0] / D, g.faces[1] / D
        ua, uf_r, uf_z = u[1][0], fin[0][0], fin[1][0]
        xc, zc = g.centers(0), g.centers(1)
    else:
        j0 = int(np.argmin(np.abs(g.centers(1) - geo["center"][1])))
        xr, xz = g.faces[0] / D, g.faces[2] / D
        ua, uf_r, uf_z = u[2][:, j0, :], fin[0][:, j0, :], fin[2][:, j0, :]
        xc, zc = g.centers(0), g.centers(2)
    vort = np.gradient(uf_r, zc, axis=0) - np.gradient(uf_z, xc, axis=1)
    fig, axs = figure(1, 2, figsize=(10, 5))
    sgn = -1.0 if geo["hi"] else 1.0
    im = axs[0].pcolormesh(xr, xz, sgn * ua / V0, cmap="viridis", shading="flat")
    fig.colorbar(im, ax=axs[0], label="mean axial velocity / V0")
    lim = np.percentile(np.abs(vort), 99.5) or 1.0
    im = axs[1].pcolormesh(xr, xz, vort * D / V0, cmap="RdBu_r", vmin=-lim * D / V0, vmax=lim * D / V0, shading="flat")
    fig.colorbar(im, ax=axs[1], label=f"vorticity D / V0 at t = {module.state.t * 1e6:.1f} us")
    for a in axs:
        a.set_xlabel("r / D" if g.dim == 2 else "x / D"), a.set_ylabel("z / D"), a.set_aspect("equal")
    out.append(save_figure(fig, out_dir / "fig08_jet_velocity_vorticity.png"))
    if geo["wall"] is None:
        return out
    r, x, ua_l, ur_l = _radial_lines(module, geo, u)
    n_wall = x.max() + 0.5 * (x[-1] - x[-2]) - x
    fig, axs = figure(1, 2, figsize=(10, 4.5))
    ks = [k for k in range(2, int(r.max() / D - 0.25) + 1)]
    ums, nhs = [], []
    for k in ks:
        i = int(np.argmin(np.abs(r / D - k)))
        axs[0].plot(ur_l[:, i] / V0, n_wall / D, label=f"r = {k} D")
    axs[0].set_ylim(0, min(2.0, n_wall.max() / D)), axs[0].set_xlabel("u_r / V0"), axs[0].set_ylabel("n / D (from wall)")
    axs[0].legend(fontsize=7)
    rep = jet_report(module, log_fit=False)
    for k in ks:
        ums.append(rep.get(f"wall_jet_um_r{k}D", (math.nan,))[0])
        nhs.append(rep.get(f"wall_jet_nhalf_r{k}D", (math.nan,))[0])
    kk = np.array(ks, float)
    axs[1].loglog(kk, ums, "o-", label="u_m / V0")
    axs[1].loglog(kk, nhs, "s-", label="n_half / D")
    if ks:
        axs[1].loglog(kk, ums[0] * (kk / kk[0]) ** -1.1, ":", label="r^-1.1 (turbulent, measured)")
        axs[1].loglog(kk, nhs[0] * (kk / kk[0]) ** 0.9, "--", label="r^0.9")
        axs[1].loglog(kk, nhs[0] * (kk / kk[0]) ** -1.0, "-.", label="r^-1 (potential flow)")
    axs[1].set_xlabel("r / D"), axs[1].legend(fontsize=7)
    steady = [k for k in ks if abs(rep.get(f"wall_jet_um_half_change_r{k}D", (math.nan,))[0]) <= SETTLED_TOL]
    a, nfit = rep["wall_jet_um_exponent"][0], int(rep["wall_jet_fit_count"][0])
    fitted = (f"u_m ~ r^{a:.2f} over {nfit} settled stations" if math.isfinite(a) else
              f"no exponent: {nfit} settled station(s) in the fit range, {FIT_MIN_STATIONS} needed")
    axs[1].set_title(f"u_m of the window's halves within {SETTLED_TOL:.0%} at r / D = "
                     f"{', '.join(map(str, steady)) or 'none'}; {fitted}", fontsize=7)
    out.append(save_figure(fig, out_dir / "fig09_wall_jet_profiles.png"))
    hist = module.wall_history
    if len(hist) > 1:
        t = np.array([h[0] for h in hist])
        img = np.array([h[1] for h in hist])
        cw = module.shear.coords[0]
        fig, axs = figure(1, 2, figsize=(10, 4.5))
        lim = np.percentile(np.abs(img), 99.5) or 1.0
        im = axs[0].pcolormesh(cw / D, t * V0 / D, img, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="nearest")
        fig.colorbar(im, ax=axs[0], label="tau_w [Pa] (+ outward)")
        fig.subplots_adjust(wspace=0.5)  # room for the colour bar's label between the panels
        axs[0].set_xlabel("r / D" if g.dim == 2 else "x / D"), axs[0].set_ylabel("t V0 / D")
        i2 = int(np.argmin(np.abs(cw - geo["center"][0] - 2.0 * D)))
        axs[1].plot(t * V0 / D, img[:, i2], label="tau_w at r = 2 D [Pa]")
        axs[1].plot(t * V0 / D, np.array([h[2] for h in hist]) * 1e3 / V0,
                    label="u_r / V0 x 1000, first cell at r = 2 D")
        axs[1].set_xlabel("t V0 / D"), axs[1].legend(fontsize=7)
        out.append(save_figure(fig, out_dir / "fig10_wall_shear_history.png"))
    return out


def near_wall_radial_velocity(module) -> float:
    """u_r of the first cell off the wall at r = 2 D (3D: on the +x half-line)."""
    geo = jet_geometry(module)
    g = module.solver.grid
    u = module.primitives()["u"]
    D = geo["D"]
    if g.dim == 2:
        i = int(np.argmin(np.abs(g.centers(0) - 2.0 * D)))
        j = -1 if module.shear.hi else 0
        return float(u[0][0, j, i])
    i = int(np.argmin(np.abs(g.centers(0) - geo["center"][0] - 2.0 * D)))
    j = int(np.argmin(np.abs(g.centers(1) - geo["center"][1])))
    k = -1 if module.shear.hi else 0
    return float(u[0][k, j, i])
