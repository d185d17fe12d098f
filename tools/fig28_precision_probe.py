"""How does fig28's CI-sized run (the golden's settings, t_end 0.5 us) move with the device and the precision?

Written for the GPU parity failure of 962dced (H100, 2026-12-25): tests/test_gpu_parity_coating.py's
fig28_al7075_plate / float32 gave pit_radius 6.008e-5 m against the golden's 6.119e-5 (-1.81 %, rtol 1e-2),
every other key inside its tolerance, float64 on CUDA inside 1e-8.  On the CPU (par28 notes, 962dced) float32
gives pit_radius +0.45 .. +0.52 % of the golden under every round-off change tried (run to run, 1 or 2 threads,
Taichi fast_math off, the table's pressure scaled by 1 +- 1e-7 .. 1e-5), +0.36 % with 2 % more sub-steps
(stable_dt x 0.98: 422 instead of 413).

Each variant runs in a fresh process (ti.init once) and prints one row: pit_radius and plastic_shortening
against the golden, max_plastic_strain, sub-steps, and the plastic shortening of the first fibres (columns
of particles at r = 6.25, 18.75, ... um; pit_radius is where it falls to half the centre's, between fibres 4
and 5) relative to the CPU float64 run made first as the reference.  Variants: DEVICE:PRECISION[:nofm][:oldg2p]
(nofm: Taichi fast_math=False; oldg2p: g2p feeds vmax |v| itself, as before 937dc51, instead of
_finite_or_inf(|v|): the kernel of 34d555e, bitwise equal to today's on the CPU in float32, 1 thread).
Each row is printed, and ``--json`` rewritten (atomically) with every row so far, as soon as its variant
returns, so a run cut short by a timeout keeps the variants that finished; a variant whose child fails is
printed as failed and recorded with its return code.  Exit status 1 when the cpu:float64 reference failed
(the rows have no fibre comparison), else 0.

    python tools/fig28_precision_probe.py cuda:float32 cuda:float32:nofm cuda:float32:oldg2p cuda:float64 cpu:float32
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from gpucav.io import atomic  # numpy only: no Taichi / Warp before a child's ti.init

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "golden" / "fig28_al7075_plate.json"
NFIB = 8


def run_one(variant: str) -> dict:
    """Run the golden's fig28 settings for one variant in this process; its summary and fibre profile."""
    parts = variant.split(":")
    device, precision, nofm = parts[0], parts[1], "nofm" in parts[2:]
    import taichi as ti

    if "oldg2p" in parts[2:]:
        import gpucav.kernels.coating.mpm as K

        @ti.func
        def _as_is(a):
            return a

        K._finite_or_inf = _as_is  # g2p is compiled at its first call and takes the name from the module then

    import gpucav.device as gd
    from gpucav import cases
    from gpucav.simulation import build_simulation

    dev = gd.select(device)
    if nofm:
        ti.init(arch=ti.cuda if dev.is_cuda else ti.cpu, default_fp=ti.f64 if precision == "float64" else ti.f32,
                log_level=ti.WARN, fast_math=False)
        gd._taichi_arch = f"{dev.kind.value}:{precision}"  # init_taichi keeps this init
    g = json.loads(GOLDEN.read_text())
    case = cases.build(g["case"], {**g["overrides"], "precision": precision}, g["params"])
    sim = build_simulation(case, dev)
    sim.advance()
    s = {k: float(v) for k, (v, _u) in sim.summary().items()}
    mpm = next(m for m in sim.modules if hasattr(m, "mpm")).mpm
    r0, short = mpm.plastic_fibre_shortening()
    return {"variant": variant, "summary": s, "r0": r0[:NFIB].tolist(), "short": short[:NFIB].tolist()}


def _row_text(row: dict, gold: dict, ref: list | None) -> str:
    """One variant's line: pit_radius, plastic_shortening, max_plastic_strain against the golden, sub-steps,
    and the first fibres' plastic shortening against the cpu:float64 reference (n/a without it)."""
    s = row["summary"]
    fib = (" ".join(f"{(b / a_ - 1) * 100:+.2f}" for a_, b in zip(ref, row["short"])) if ref is not None
           else "n/a (no cpu:float64 reference)")
    rel = {k: (s[k] / gold[k] - 1) * 100 for k in ("pit_radius", "plastic_shortening", "max_plastic_strain")}
    return (f"{row['variant']:20s} pit_radius {s['pit_radius']:.6e} ({rel['pit_radius']:+.2f} %)"
            f"  plastic_shortening {rel['plastic_shortening']:+.2f} %"
            f"  max_plastic_strain {rel['max_plastic_strain']:+.2f} %"
            f"  substeps {s['mpm_substeps']:.0f}  fibres vs cpu:float64 [%] {fib}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("variants", nargs="*", default=["cuda:float32", "cuda:float32:nofm", "cuda:float32:oldg2p",
                                                     "cuda:float64", "cpu:float32"])
    ap.add_argument("--json", help="also write the rows to this file (rewritten after every variant)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        print("ROW " + json.dumps(run_one(a.child)), flush=True)
        return 0
    gold = {k: v["value"] for k, v in json.loads(GOLDEN.read_text())["summary"].items()}
    print(f"golden pit_radius {gold['pit_radius']:.6e} m, plastic_shortening {gold['plastic_shortening']:.6e} m",
          flush=True)
    rows, ref = [], None
    for k, v in enumerate(["cpu:float64", *a.variants]):
        p = subprocess.run([sys.executable, __file__, "--child", v], capture_output=True, text=True)
        line = [x for x in p.stdout.splitlines() if x.startswith("ROW ")]
        if p.returncode or not line:
            print(f"{v}: failed (rc {p.returncode})\n{p.stderr[-2000:]}", flush=True)
            rows.append({"variant": v, "failed": True, "rc": p.returncode})
        else:
            row = json.loads(line[-1][4:])
            rows.append(row)
            if k == 0:  # the reference run
                ref = row["short"]
                print(f"fibre r0 [um] {' '.join(f'{r * 1e6:.2f}' for r in row['r0'])}", flush=True)
            print(_row_text(row, gold, ref), flush=True)
        if a.json:
            atomic.write_json(a.json, rows)
    return 0 if ref is not None else 1


if __name__ == "__main__":
    sys.exit(main())
