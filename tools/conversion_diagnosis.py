"""Diagnosis of issue 12 (nuclei_conversion): why the resolved gas pocket departs from the Keller-Herring ODE.

Runs the ``nuclei_conversion`` case on the CPU with a hook on Conversion._record (called every coupled step) that
records, from the whole fluid state:

* the gas volume (sum alpha_g (1 - alpha_nuclei) V_cell, whole bubble = 8 x the octant), the same above
  alpha_min, and the volume of the cells more than half gas; the gas mass and internal energy, hence the mean
  gas pressure p_g = (gamma - 1) E / V and the gas entropy measure p_g / rho_g^gamma;
* the liquid pressure: a least-squares fit p = A + B / r over the pure-liquid cells (alpha_liquid > 0.999)
  farther than R + 1.5 dx from the centre, the liquid pressure next to the pocket (pure-liquid cells within
  R + 1.5 dx), its minimum, and the pressure of the outer cell layer (far-field faces);
* the liquid kinetic energy (8 x the octant) against the exact 2 pi rho R^3 R'^2 (1 - R / L) of a sphere in an
  incompressible liquid up to the radius L of the domain;
* the fluid counters (pressure floor, alpha floor).

The gas-volume columns (R, pg, pg_isen, s) mean something only while the bubble is resolved (phase 1; phase 0 =
nucleus: the fluid holds only the alpha_min trace then).  Writes ``diag.npz`` plus a text table into the output folder.  Then compares with the Keller-Herring ODE
restarted at the up-conversion (R, R', p_g of the event).

Usage: .venv/bin/python tools/conversion_diagnosis.py OUT [--param k=v ...] [--set k=v ...] [--device cpu|cuda]
(per-step host copies of the whole fluid state: fine up to ~48^3; findings in docs/notes/issue12-conversion-diagnosis.md)
Also writes ``headline.json`` (and prints it as a HEADLINE line): pg/isen - 1 and R/R_rs - 1 at R_max and before the
way back, and the summary's error keys (the table of docs/notes/relax-entropy.md).  The case relaxes with
fluid.relaxation_energy 'relaxed' since relax-entropy; ``--set fluid.relaxation_energy=frozen`` gives session 7's
runs.  ``--no-relax-reset``: a diagnostic build of the relaxation without its step-3 phase-energy reset.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gpucav import cases  # noqa: E402
from gpucav.bubble import BubbleParams, keller_herring_accel  # noqa: E402
from gpucav.device import select as select_device  # noqa: E402
from gpucav.driving import driving_pressure, driving_pressure_rate  # noqa: E402
from gpucav.nuclei import conversion as conv_mod  # noqa: E402
from gpucav.runner import run_case  # noqa: E402

REC: list[dict] = []
LAST: dict = {}  # per-cell gas state of the last step (saved as last_cells.npz)


def _hook(self, t: float) -> None:
    ORIG(self, t)
    fs = self.fs
    g, N = self.g, self.N
    grid = fs.grid
    q = grid.interior(self.fluid.state.q.numpy()).astype(float)
    w = grid.interior(fs.w.numpy()).astype(float)
    a = self.solver.field.numpy()[0].astype(float)
    vol = grid.cell_volumes() * (1.0 - a)
    x = [grid.centers(d) for d in range(3)]
    X = np.stack(np.meshgrid(x[0], x[1], x[2], indexing="ij"), axis=-1).transpose(2, 1, 0, 3)  # (k, j, i, 3)
    r = np.linalg.norm(X, axis=-1)
    ag = q[g]
    al = 1.0 - ag
    p = w[2 * N + 3]
    u = w[2 * N:2 * N + 3]
    rho = q[N:2 * N].sum(axis=0)
    V = 8 * float((ag * vol).sum())
    Vx = 8 * float((np.maximum(ag - self.alpha_min, 0) * vol).sum())
    Vh = 8 * float(((ag > 0.5) * grid.cell_volumes()).sum())
    M = 8 * float((q[N + g] * vol).sum())
    E = 8 * float((q[2 * N + g] * vol).sum())
    pg = self.G * E / V
    pgw = 8 * float((ag * p * vol).sum()) / V  # the cells' (relaxed) pressure, gas-volume weighted
    R = (3 * V / (4 * math.pi)) ** (1 / 3)
    dx = float(self.dx.max())
    liq = al > 0.999
    far = liq & (r > R + 1.5 * dx)
    near = liq & (r <= R + 1.5 * dx)
    A = B = math.nan
    if far.sum() >= 8:
        Mx = np.stack([np.ones(far.sum()), 1.0 / r[far]], axis=1)
        A, B = np.linalg.lstsq(Mx, p[far], rcond=None)[0]
    outer = np.zeros_like(liq)
    outer[-1, :, :] = outer[:, -1, :] = outer[:, :, -1] = True
    ke = 8 * float((0.5 * rho * (u * u).sum(axis=0) * grid.cell_volumes() * (1 - a)).sum())
    cnt = fs.counters.numpy().tolist() if hasattr(fs, "counters") else []
    ph = 1 if any(pk.ident == 0 for pk in self.pockets) else (0 if (self.solver.used and int(self._get("active", 0))) else -1)
    LAST.update(t=t, ag=ag, rho_g=q[N + g] / np.maximum(ag, 1e-300), rhoe_g=q[2 * N + g] / np.maximum(ag, 1e-300),
                p=p, r=r, a_nuc=a)
    REC.append({"t": t, "phase": ph, "R_track": self.track[-1][1] if self.track else math.nan, "V": V, "Vx": Vx,
                "Vh": Vh, "R": R, "M": M, "E": E, "pg": pg, "pgw": pgw, "s": pg / (M / V) ** 1.4, "A": A, "B": B,
                "p_near": float(p[near].mean()) if near.any() else math.nan,
                "p_liq_min": float(p[liq].min()) if liq.any() else math.nan, "p_outer": float(p[outer].mean()),
                "p_min": float(p.min()), "ke": ke, "counters": cnt, "a_nuc_max": float(a.max()),
                "n_gas_cells": int((ag > 0.5).sum()), "n_mixed": int(((ag > 1e-3) & (ag < 0.999)).sum()),
                "ag_corner": float(ag[0, 0, 0]), "p_corner": float(p[0, 0, 0]),
                "L": float(x[0][-1] + 0.5 * dx), **_nucleus(self)})


def _nucleus(self) -> dict:
    """Nucleus 0's state after this step (NaN while it is not an active nucleus): R, R', R'', sigma, p_enc (p_new,
    the sample after the self-correction), the self-correction pself (raw sample = p_enc + pself), p_old."""
    s = self.solver
    names = ("R", "Rd", "Rdd", "sigma", "p_new", "pself", "p_old", "a_s")
    on = bool(s.used) and int(self._get("active", 0))
    return {f"nuc_{n}": (float(getattr(s, n)[0:1].numpy()[0]) if on else math.nan) for n in names}


def ode(R0, Rd0, pg_at_R0, t0, t1, case):
    liq = case.liquid
    prm = BubbleParams(R0, pg_at_R0, 1.4, liq.vapor_pressure, 0.0, 0.0, liq.density, liq.sound_speed, 1.0, 1.0, 1.0)
    drv = case.driving

    def f(t, y):
        return [y[1], keller_herring_accel(y[0], y[1], driving_pressure(drv, max(t, 0.0)), prm,
                                           dp_enc_dt=driving_pressure_rate(drv, t))]
    return solve_ivp(f, (t0, t1), [R0, Rd0], method="Radau", rtol=1e-10, atol=[1e-15, 1e-9], dense_output=True)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--param", action="append", default=[])
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--device", default="cpu", help="cpu (default) or cuda")
    ap.add_argument("--restart", default=None, help="go on from this checkpoint (its case: --param / --set as written)")
    ap.add_argument("--force-restart", action="store_true",
                    help="diagnostic: restart even where the case differs from the checkpoint's (nuclei options)")
    ap.add_argument("--no-relax-reset", action="store_true",
                    help="diagnostic: relaxation without step 3's reset of the phase energies (kernels/fluid/relax.py)")
    a = ap.parse_args()
    if a.no_relax_reset:
        from gpucav.fluid import solver as solver_mod
        from gpucav.kernels.fluid import stage_kernels_for

        solver_mod.stage_kernels_for = lambda real, n, d, e="frozen": stage_kernels_for(real, n, d, e, False)
    case = cases.build("nuclei_conversion", cases.parse_sets(a.set), a.param)
    global ORIG
    ORIG = conv_mod.Conversion._record
    conv_mod.Conversion._record = _hook
    holder = {}
    orig_summary = conv_mod.Conversion.summary

    def summ(self, series):
        holder["events"] = self.events
        holder["conv"] = self
        return orig_summary(self, series)
    conv_mod.Conversion.summary = summ
    if a.force_restart:
        import gpucav.runner as runner_mod
        runner_mod.check_restart_compatible = lambda case, saved: None
    res = run_case(case, a.out, select_device(a.device), progress=False, restart=a.restart)
    out = Path(a.out)
    ev = holder.get("events", [])
    keys = [k for k in REC[0] if k != "counters"]
    arr = {k: np.array([r[k] for r in REC]) for k in keys}
    arr["counters"] = np.array([r["counters"] for r in REC])
    t = arr["t"]
    # the ODE from t = 0 and restarted at the first up conversion (R, R', p_g of the event)
    liq = case.liquid
    pg0 = case.driving.p0
    R0 = case.nuclei.bubbles[0].R0
    full = ode(R0, 0.0, pg0, 0.0, case.time.t_end, case)
    arr["R_ode"], arr["Rd_ode"] = full.sol(t)
    up = next((e for e in ev if e["kind"] == "up"), None)
    down = next((e for e in ev if e["kind"] == "down"), None)
    arr["p_inf"] = np.asarray(driving_pressure(case.driving, t))
    if up is not None:
        rs = ode(up["R"], up["Rd"], up["p_gas"], up["t"], case.time.t_end, case)
        m = t >= up["t"]
        Rr, Rdr = np.full_like(t, np.nan), np.full_like(t, np.nan)
        Rr[m], Rdr[m] = rs.sol(t[m])
        arr["R_rs"], arr["Rd_rs"] = Rr, Rdr
        Rdd = np.array([keller_herring_accel(R_, Rd_, driving_pressure(case.driving, tt),
                                             BubbleParams(up["R"], up["p_gas"], 1.4, liq.vapor_pressure, 0.0, 0.0,
                                                          liq.density, liq.sound_speed, 1, 1, 1),
                                             dp_enc_dt=driving_pressure_rate(case.driving, tt))
                        if np.isfinite(R_) else np.nan for tt, R_, Rd_ in zip(t, Rr, Rdr)])
        arr["Rdd_rs"] = Rdd
        arr["B_rs"] = liq.density * (Rr**2 * Rdd + 2 * Rr * Rdr**2)
        arr["pg_rs"] = up["p_gas"] * (up["R"] / Rr) ** (3 * 1.4)
        arr["pg_isen"] = up["p_gas"] * (4 / 3 * math.pi * up["R"]**3 / arr["V"]) ** 1.4  # adiabat at the pocket's V
        arr["ke_rs"] = 2 * math.pi * liq.density * Rr**3 * Rdr**2 * (1 - Rr / arr["L"])
    Rd_num = np.gradient(arr["R"], t)
    arr["Rd_num"] = Rd_num
    arr["ke_exact_num"] = 2 * math.pi * liq.density * arr["R"]**3 * Rd_num**2 * (1 - arr["R"] / arr["L"])
    np.savez(out / "diag.npz", **arr)
    np.savez(out / "last_cells.npz", **LAST)
    (out / "events.json").write_text(json.dumps(ev, indent=1, default=float))
    cols = ["t", "phase", "R_track", "R", "R_ode", "R_rs", "pg", "pg_isen", "pg_rs", "A", "p_inf", "B", "B_rs",
            "p_near", "p_liq_min", "ke", "ke_exact_num", "ke_rs", "n_gas_cells", "n_mixed"]
    with open(out / "diag.txt", "w") as fh:
        fh.write(" ".join(f"{c:>11s}" for c in cols) + "\n")
        for i in range(0, len(t), max(1, len(t) // 80)):
            fh.write(" ".join(f"{arr[c][i]:11.4g}" if c in arr else f"{'-':>11s}" for c in cols) + "\n")
    print(json.dumps({k: v for k, v in res.summary.items()} if hasattr(res, "summary") else {}, default=str)[:3000])
    head = headline(arr, res.summary if hasattr(res, "summary") else {})
    conv = holder.get("conv")
    if conv is not None and conv.probe and conv.probe_cell is not None:  # the pressure spike of each conversion
        from gpucav.nuclei.conversion_report import driving_amplitude, spike_at

        tp, pp = (np.array([x[i] for x in conv.probe]) for i in (0, 1))
        xp = np.asarray(conv.ginfo.lo) + (np.asarray(conv.probe_cell) + 0.5) * conv.dx
        far = max((float(np.linalg.norm(xp - np.asarray(e["center"]))) for e in ev), default=0.0)
        amp = driving_amplitude(case.driving, case.time.t_end)
        head["spikes"] = [[e["kind"], float(e["t"]), spike_at(tp, pp, e["t"], 2.0 * far / conv.liquid.c) / amp] for e in ev]
        np.savez(out / "probe.npz", t=tp, p=pp)
    (out / "headline.json").write_text(json.dumps(head, indent=1))
    print("HEADLINE " + json.dumps(head))
    return 0


def headline(arr: dict, summary: dict) -> dict:
    """The numbers of docs/notes/issue12-conversion-diagnosis.md's table: the gas' mean pressure against its adiabat
    (pg/isen - 1) and the pocket against the ODE restarted at up (R/R_rs - 1) at R_max of the resolved phase and at
    its last step (before the way back); the heat Q/E0; the summary's error keys."""
    out = {}
    res = np.flatnonzero(arr["phase"] == 1)
    if res.size and "pg_isen" in arr:
        ends = res[np.flatnonzero(np.diff(res) > 1)]  # last resolved step before the first way back (if any)
        j = int(ends[0]) if ends.size else int(res[-1])
        first = res[res <= j]
        i = first[np.nanargmax(arr["R"][first])]
        for tag, k in (("R_max", i), ("before_down", j)):
            out[f"t_{tag}"] = float(arr["t"][k])
            out[f"pg_isen_m1_{tag}"] = float(arr["pg"][k] / arr["pg_isen"][k] - 1)
            out[f"R_rs_m1_{tag}"] = float(arr["R"][k] / arr["R_rs"][k] - 1)
        out["R_max"] = float(arr["R"][i])
    for k in ("R_eq_error_max", "R_eq_error_resolved_max", "R_eq_error_after_down_max", "R_eq_error_at_down",
              "R_eq_error_at_up", "conversions_up", "conversions_down", "gas_mass_error"):
        v = summary.get(k)
        if v is not None:
            if isinstance(v, dict):
                v = v.get("value")
            elif isinstance(v, (tuple, list)):
                v = v[0]
            out[k] = float(v)
    cnt = arr.get("counters")
    if cnt is not None and len(cnt) and len(cnt[-1]):
        out["counters_last"] = [int(c) for c in cnt[-1]]
    return out


if __name__ == "__main__":
    raise SystemExit(main())
