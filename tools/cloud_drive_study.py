#!/usr/bin/env python3
"""What the far field of bubble_cloud_collapse delivers at the cloud, and the cloud against its references.

    tools/cloud_drive_study.py drive [--param k=v ...]   # fluid only (no nuclei): centre and nuclei pressure
    tools/cloud_drive_study.py fit --param compensate=false [--param dx=20e-6]   # a_eff of the sphere model
    tools/cloud_drive_study.py cloud [--param k=v ...]   # the two-way case: per shell vs interacting bubbles

``drive``: the case without its nuclei (the grid's own field), the pressure of the cell at the centre and the
trilinear pressure at every nucleus position after every step, against the nominal drive (the references'
p_inf, nuclei.reference_driving) and against the spherical incident wave about the centre
(gpucav.nuclei.cloud_reference.spherical_wave_drive); errors in % of dp.  ``fit``: the effective radius a_eff of
the sphere whose centre response p(0, t) = q(t - T) + T q'(t - T), T = a_eff / c, best fits (least squares) the
centre pressure under the nominal drive on the faces (compensate=false): cases/bubble_cloud_collapse.py's
A_EFF_OVER_L.  ``cloud``: the case as is, its per-shell summary against the *_interacting (incompressible) and *_retarded
(interaction a travel time late) keys.
CPU (2-core box): drive ~10-20 s at dx = 40 um, ~1.3 min at 20 um; cloud ~25-45 s.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time

import numpy as np
from scipy.interpolate import RegularGridInterpolator
from scipy.optimize import minimize_scalar

from gpucav import cases
from gpucav.device import select
from gpucav.driving import driving_pressure, driving_pressure_rate
from gpucav.nuclei.cloud_reference import spherical_wave_drive
from gpucav.simulation import build_simulation

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1] / "cases"))
import bubble_cloud_collapse as bcc  # noqa: E402


def grid_drive(case):
    """Fluid-only run of ``case`` (nuclei removed): t (m,), centre-cell p (m,), p at the nuclei (m, n), r (n,)."""
    pos = np.array([b.position for b in case.nuclei.bubbles])
    sim = build_simulation(dataclasses.replace(case, nuclei=None), select("cpu"))
    g = sim.fluid.solver.grid
    xc = [g.centers(a) for a in range(3)]
    ts, pc, pn = [], [], []

    def record(t):
        p = sim.fluid.solver.primitives_numpy()["p"]  # (k, j, i)
        ts.append(t)
        pc.append(float(p[0, 0, 0]))
        f = RegularGridInterpolator((xc[2], xc[1], xc[0]), p, bounds_error=False, fill_value=None)
        pn.append(f(pos[:, ::-1]))

    record(0.0)
    sim.on_progress = record
    sim.advance()
    return np.array(ts), np.array(pc), np.array(pn), np.linalg.norm(pos, axis=1)


def drive_errors(case, t, pc, pn, r):
    """Errors of the delivered drive in units of dp: centre vs nominal, nuclei vs nominal and vs the spherical
    incident wave, over the run; and the dip minima."""
    drv = case.nuclei.reference_driving
    dp = abs(drv.amplitude)
    nom = driving_pressure(drv, t)
    inc_p, _ = spherical_wave_drive(lambda x: driving_pressure(drv, x), lambda x: driving_pressure_rate(drv, x),
                                    r, bcc.water_sound_speed(drv.p0), float(t[-1]))
    inc = np.array([inc_p(x) for x in t])
    return {"centre_max_err": float(np.abs(pc - nom).max() / dp),
            "centre_rms_err": float(np.sqrt(np.mean((pc - nom) ** 2)) / dp),
            "centre_min": float(pc.min()), "t_centre_min": float(t[pc.argmin()]),
            "nominal_min": float(nom.min()), "t_nominal_min": float(t[nom.argmin()]),
            "nuclei_vs_nominal_max_err": float(np.abs(pn - nom[:, None]).max() / dp),
            "nuclei_vs_incident_max_err": float(np.abs(pn - inc).max() / dp),
            "nuclei_vs_incident_rms_err": float(np.sqrt(np.mean((pn - inc) ** 2)) / dp),
            "nuclei_min_range": (float(pn.min(0).min()), float(pn.min(0).max())),
            "incident_min_range": (float(inc.min(0).min()), float(inc.min(0).max()))}


def fit_a_eff(case, t, pc) -> tuple[float, float]:
    """(a_eff, rms error / dp) of the sphere model's centre response to the far field's own drive."""
    drv = case.driving
    c = bcc.water_sound_speed(drv.p0)
    dp = abs(case.nuclei.reference_driving.amplitude)

    def err(a):
        T = a / c
        m = driving_pressure(drv, t - T) - drv.p0 + T * driving_pressure_rate(drv, t - T)
        return float(np.sqrt(np.mean((pc - drv.p0 - m) ** 2)) / dp)

    L = case.fluid.axes[0].hi
    res = minimize_scalar(err, bounds=(L, 2 * L), method="bounded", options={"xatol": 1e-9})
    return float(res.x), float(res.fun)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("drive", "fit", "cloud"))
    ap.add_argument("--param", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = ap.parse_args(argv)
    case = cases.build("bubble_cloud_collapse", cases.parse_sets(a.set), cases.parse_sets(a.param))
    t0 = time.perf_counter()
    if a.what in ("drive", "fit"):
        t, pc, pn, r = grid_drive(case)
        print(f"fluid-only run: {len(t) - 1} steps, {time.perf_counter() - t0:.1f} s; L = {case.fluid.axes[0].hi:.4g} m")
        for k, v in drive_errors(case, t, pc, pn, r).items():
            print(f"  {k}: {v}")
        if a.what == "fit":
            a_eff, e = fit_a_eff(case, t, pc)
            print(f"  a_eff = {a_eff:.5g} m = {a_eff / case.fluid.axes[0].hi:.4f} L (rms {100 * e:.2f} % dp)")
        return 0
    sim = build_simulation(case, select("cpu"))
    sim.advance()
    s = {k: v[0] for k, v in sim.summary().items()}
    print(f"two-way run: {sim.step_count} steps, {time.perf_counter() - t0:.1f} s")
    for k in ("collapsed_fraction", "reference_R_max", "reference_collapse_time", "reference_peak_pressure",
              "nuclei_cap_hits", "fluid_pressure_floor_count"):
        print(f"  {k}: {s.get(k)}")
    for k in range(case.nuclei.shells):
        if not s.get(f"shell{k}_count"):
            continue
        row = [f"shell{k} n={s[f'shell{k}_count']:.0f}"]
        for key, scale, unit in (("R_max", 1e6, "um"), ("collapse_time", 1e6, "us"), ("peak_pressure", 1e-6, "MPa")):
            v = s[f"shell{k}_{key}"]
            cmp = []
            for tag in ("interacting", "retarded"):
                ref = s.get(f"shell{k}_{key}_{tag}", math.nan)
                cmp.append(f"{tag} {ref * scale:.4g} ({100 * (v / ref - 1):+.2f} %)")
            row.append(f"{key} {v * scale:.4g} {unit} vs " + ", ".join(cmp))
        print("  " + "; ".join(row))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
