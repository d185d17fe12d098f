"""A static model of deposit_gather_near's memory reads on the GPU, from a CPU run: for every warp (32 consecutive
cells of one x row, the launch's thread order) and every step of its loops over the +-reach rows and their
nuclei, the distinct 128-byte lines that the warp's active lanes touch with each of the 17 reads of one
(cell, nucleus) pair, for three layouts of DepositRows:

* ``old``: one array per quantity, nucleus-major (tools/nuclei_stored_kernel.py: home / span vec3i, wgt[t, a, m],
  zprod / vol / vrate / vacc / rdep, force vec3d);
* ``packed``: one record per nucleus (geo[t, 8] int32, rec[t, 8 + 3 width] f64; commit be95642, replaced);
* ``quantity-major``: geo[c, t], rec[c, t] with t fastest (kernels/nuclei/projection.py since 767965a).

    python tools/nuclei_gather_lines.py [--n 32] [--count 1966] [--lead 2]

The state is the bench's (gpucav/benches/nuclei.py bench_case, CPU, after ``--lead`` coupled steps); the default
count gives the density of 10^6 nuclei on 256^3 (0.48 a cell in the central half).  Lanes: cells with the near
mask set, and within them the lanes whose nucleus range is not yet exhausted; each lane reads its own kernel
table column (direct hit only: mirror terms at the faces are left out).  Pure numpy, minutes at 32^3.
It also models a flat loop, which was tried and not kept. In that loop each pass of a lane takes its next
nucleus or moves to the next row of cells, so the lanes wait for the slowest lane's total, not for every row's
slowest lane.

First result (32^3, 1966 nuclei, 2026-12-25), nested loops (the kernel's): per warp pair-step old 33.2 lines,
packed 58.8, quantity-major 25.3 (the three table reads 13.0 -> 8.5); 10.6 active lanes and 4.2 distinct nuclei
per warp pair-step.  Flat loop: 61276 pair passes instead of 63406 (11.0 active lanes), but 75.8 lines a pass
(quantity-major): the lanes drift to different rows, and their reads scatter.  In all that is 4.65e6 lines
against the nested loops' 1.61e6, so the flat loop was dropped.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

import numpy as np  # noqa: E402

LINE = 128
B = 1 << 40  # distinct arrays: far apart


def _lines(addr: np.ndarray) -> int:
    return len(np.unique(addr // LINE))


def pair_lines(tt: np.ndarray, cols: tuple, cap: int, width: int) -> dict[str, int]:
    """Lines touched by the 17 reads of one warp pair-step (nuclei tt of the active lanes, their table columns
    cols per axis), per layout."""
    old = sum(_lines(arr * B + tt * 12 + 4 * c) for arr in range(2) for c in range(3))
    old += sum(_lines(2 * B + ((tt * 3 + ax) * width + col) * 8) for ax, col in enumerate(cols))
    old += sum(_lines((3 + arr) * B + tt * 8) for arr in range(5))
    old += sum(_lines(8 * B + tt * 24 + 8 * c) for c in range(3))
    rw = 8 + 3 * width
    packed = sum(_lines(9 * B + tt * 32 + 4 * c) for c in range(6))
    packed += sum(_lines(10 * B + (tt * rw + 8 + ax * width + col) * 8) for ax, col in enumerate(cols))
    packed += sum(_lines(10 * B + (tt * rw + c) * 8) for c in range(8))
    qm_tab = sum(_lines(12 * B + ((8 + ax * width + col) * cap + tt) * 8) for ax, col in enumerate(cols))
    qm = sum(_lines(11 * B + (c * cap + tt) * 4) for c in range(6)) + qm_tab
    qm += sum(_lines(12 * B + (c * cap + tt) * 8) for c in range(8))
    old_tab = sum(_lines(2 * B + ((tt * 3 + ax) * width + col) * 8) for ax, col in enumerate(cols))
    return {"old": old, "packed": packed, "quantity-major": qm, "tables old": old_tab, "tables quantity-major": qm_tab}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=32)
    ap.add_argument("--count", type=int, default=1966)
    ap.add_argument("--lead", type=int, default=2)
    a = ap.parse_args(argv)

    import nuclei_kernel_bench

    ns = argparse.Namespace(n=a.n, count=a.count, device="cpu", lead=a.lead, kernel_width=1.0, max_stencil=4,
                            precision="float32")
    _, nu, _ = nuclei_kernel_bench.build(ns)
    s = nu.solver
    reach = int(s.maxima.numpy()[0])
    width = 2 * reach + 1
    lb, near = s._lb[1].numpy(), s._near[0].numpy()
    home = s.home.numpy()[s.order.numpy()].astype(np.int64)  # gather row t: the t-th nucleus of the sort
    sp = s.gather_rows.geo.numpy()[3:6].T.astype(np.int64)  # each gather row's half-widths (deposit_rows)
    nx, ny, nz = s.grid.cells
    tot: dict[str, float] = {}
    flat: dict[str, float] = {}
    steps = lanes = distinct = 0
    fsteps = fpair_steps = 0
    for k in range(nz):
        for j in range(ny):
            for i0 in range(0, nx, 32):
                ii = np.arange(i0, min(i0 + 32, nx))
                ii = ii[near[k, j, ii] != 0]
                if not ii.size:
                    continue
                # the flat loop (tried, not kept): lane by lane, its passes in order -- a nucleus t, or -1 for a
                # pass that moves to the next row of cells
                seqs = []
                for lane in ii:
                    seq = []
                    for kk in range(max(k - reach, 0), min(k + reach, nz - 1) + 1):
                        for jj in range(max(j - reach, 0), min(j + reach, ny - 1) + 1):
                            if seq or kk != max(k - reach, 0) or jj != max(j - reach, 0):
                                seq.append(-1)
                            row = (kk * ny + jj) * nx
                            seq.extend(range(int(lb[row + max(lane - reach, 0)]),
                                             int(lb[row + min(lane + reach, nx - 1) + 1])))
                    seqs.append(seq)
                width_w = max(len(x) for x in seqs)
                grid = np.full((len(ii), width_w), -1, dtype=np.int64)
                for r, x in enumerate(seqs):
                    grid[r, :len(x)] = x
                fsteps += width_w
                for q in range(width_w):
                    act = grid[:, q] >= 0
                    if not act.any():
                        continue
                    fpair_steps += 1
                    tt, ci = grid[act, q], ii[act]
                    h, hs = home[tt], sp[tt]
                    cols = (ci - h[:, 0] + hs[:, 0], j - h[:, 1] + hs[:, 1], k - h[:, 2] + hs[:, 2])
                    for key, v in pair_lines(tt, cols, s.capacity, width).items():
                        flat[key] = flat.get(key, 0) + v
                for kk in range(max(k - reach, 0), min(k + reach, nz - 1) + 1):
                    for jj in range(max(j - reach, 0), min(j + reach, ny - 1) + 1):
                        row = (kk * ny + jj) * nx
                        st = lb[row + np.maximum(ii - reach, 0)].astype(np.int64)
                        en = lb[row + np.minimum(ii + reach, nx - 1) + 1].astype(np.int64)
                        for q in range(int((en - st).max(initial=0))):
                            act = st + q < en
                            tt, ci = st[act] + q, ii[act]
                            h, hs = home[tt], sp[tt]
                            cols = (ci - h[:, 0] + hs[:, 0], j - h[:, 1] + hs[:, 1], k - h[:, 2] + hs[:, 2])
                            for key, v in pair_lines(tt, cols, s.capacity, width).items():
                                tot[key] = tot.get(key, 0) + v
                            steps += 1
                            lanes += len(tt)
                            distinct += len(np.unique(tt))
    if not steps:
        print("no (cell, nucleus) pairs")
        return 1
    print(f"{a.n}^3, {int(s.active.numpy().sum())} nuclei, reach {reach}: {lanes} (cell, nucleus) pairs")
    print(f"nested loops (the kernel's): {steps} warp pair-steps, {lanes / steps:.1f} active lanes and "
          f"{distinct / steps:.1f} distinct nuclei each; 128-byte lines a warp pair-step (17 reads): "
          + ", ".join(f"{k} {v / steps:.1f}" for k, v in tot.items())
          + "; lines in all: " + ", ".join(f"{k} {v:.3g}" for k, v in tot.items()))
    print(f"flat loop (tried, not kept): {fsteps} warp passes ({fpair_steps} with a pair), {lanes / fpair_steps:.1f} active "
          "lanes a pair pass; lines a pair pass: " + ", ".join(f"{k} {v / fpair_steps:.1f}" for k, v in flat.items())
          + "; lines in all: " + ", ".join(f"{k} {v:.3g}" for k, v in flat.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
