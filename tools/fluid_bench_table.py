"""Markdown tables (README "Benchmarks") from one or more `gpucav bench fluid --json FILE` results.

    python tools/fluid_bench_table.py docs/bench/h100_fluid_issue18_256.json [more.json ...]

Rows: path, precision, grid, grind time with the host clock (one host sync per step, the path before
issue 18), the device clock (K steps per host read) and the CUDA graph of K steps, the best effective
bandwidth with its fraction of the card's peak, bytes per padded cell (before issue 18 where it applies),
the largest cube in the memory the bench was given; then the r-z step rates.
"""
from __future__ import annotations

import json
import sys


def _f(x, fmt="{:.4f}"):
    return "-" if x is None else fmt.format(x)


def rows(res: dict) -> list[str]:
    out = []
    peak = res.get("peak_bandwidth_GBs")
    for r in res["results"]:
        cube = next((v for k, v in r.items() if k.startswith("largest_cubic_grid_")), None)
        best_bw = max(r.get("effective_bandwidth_GBs") or 0, r.get("clock_effective_bandwidth_GBs") or 0,
                      r.get("graph_effective_bandwidth_GBs") or 0)
        frac = f" ({100 * best_bw / peak:.0f} %)" if peak else ""
        before = r.get("bytes_per_cell_before_issue18")
        grid = round(r["cells"] ** (1 / 3))
        out.append(f"| {r['path']} | {r['precision']} | {grid}^3 | {_f(r['grind_ns'])} | {_f(r.get('clock_grind_ns'))} | "
                   f"{_f(r.get('graph_grind_ns'))} | {best_bw:.4g} GB/s{frac} | {r['bytes_per_cell']:.0f}"
                   f"{'' if before is None else f' ({before:.0f})'} | {cube}^3 |")
    return out


def rz_rows(res: dict) -> list[str]:
    return [f"| {r['grid']} | {r['path']} | {r['precision']} | {r['host_clock_steps_per_s']:.0f} | "
            f"{r['device_clock_steps_per_s']:.0f} | {_f(r.get('graph_steps_per_s'), '{:.0f}')} |"
            for r in res.get("rz", [])]


def main(paths: list[str]) -> int:
    results = [json.loads(open(p).read()) for p in paths]
    print("| path | precision | grid | grind, host clock [ns] | device clock | CUDA graph | best effective bandwidth "
          "| bytes/cell (before) | largest cube |")
    print("|---|---|---|---|---|---|---|---|---|")
    for res in results:
        for line in rows(res):
            print(line)
    rz = [line for res in results for line in rz_rows(res)]
    if rz:
        print()
        print("| r-z grid | path | precision | steps/s, host clock | device clock | CUDA graph |")
        print("|---|---|---|---|---|---|")
        for line in rz:
            print(line)
    devices = sorted({res["device"] for res in results})
    print(f"\nDevice: {', '.join(devices)}; K = {results[0].get('graph_steps')} steps per host read / graph.")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
