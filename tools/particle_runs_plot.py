"""Several particle runs in one picture: the body's displacement along x (the bubble-to-particle line in the
fig21 / fig23 / fig26 cases: bubble centre at x = 0, particle at +x, so + = away from the bubble), the gap of its
lowest point above the wall, and the bubble's equivalent radius, each from a run's series.h5.

    python tools/particle_runs_plot.py OUT.png RUN_DIR[=LABEL] [RUN_DIR[=LABEL] ...] [--title T]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def _load(run: Path) -> dict:
    path = run / "series.h5"
    if not path.exists():
        raise SystemExit(f"{path}: no series.h5 (a finished particle run writes one)")
    with h5py.File(path, "r") as f:
        need = ("t", "particle_x", "particle_gap", "fluid_R_eq")
        missing = [k for k in need if k not in f]
        if missing:
            raise SystemExit(f"{path}: missing {', '.join(missing)} (not a bubble + particle run?)")
        return {k: f[k][...] for k in need}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("runs", nargs="+", help="RUN_DIR or RUN_DIR=LABEL")
    ap.add_argument("--title", default="")
    a = ap.parse_args(argv)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for spec in a.runs:
        run, _, label = spec.partition("=")
        s = _load(Path(run))
        t = s["t"] * 1e6
        line, = axes[0].plot(t, (s["particle_x"] - s["particle_x"][0]) * 1e6, label=label or Path(run).name)
        axes[1].plot(t, s["particle_gap"] * 1e6, color=line.get_color())
        axes[2].plot(t, s["fluid_R_eq"] * 1e6, color=line.get_color())
    axes[0].axhline(0.0, color="0.7", lw=0.8)
    axes[0].set_ylabel("particle x - x(0) [um] (+ = away from the bubble)")
    axes[1].set_ylabel("gap of the lowest point above the wall [um]")
    axes[2].set_ylabel("bubble R_eq [um]")
    for ax in axes:
        ax.set_xlabel("t [us]")
    axes[0].legend(fontsize=8)
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    a.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
