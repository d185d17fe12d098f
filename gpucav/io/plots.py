"""PNG plots (matplotlib, Agg backend, written atomically)."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .atomic import atomic_path


# matplotlib is imported inside the functions: the Agg backend must be chosen before pyplot loads, and
# runs that make no plots (output.plots = false, benchmarks, GPU jobs) never pay for the import.


def figure(*args, **kwargs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(*args, **kwargs)


def save_figure(fig, path: str | os.PathLike, dpi: int = 130) -> Path:
    import matplotlib.pyplot as plt

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return Path(path)


def plot_bubble_history(path, series: dict[str, np.ndarray], title: str = "") -> Path:
    """Paper Fig. 2 style: imposed pressure and bubble radius against time."""
    t_us = series["t"] * 1e6
    fig, ax = figure(figsize=(6.4, 4.0))
    ax.plot(t_us, series["p_inf"] / 1e6, color="tab:blue", label="imposed pressure")
    ax.plot(t_us, series["p_gas"] / 1e6, color="tab:green", ls="--", label="gas pressure")
    ax.set_xlabel("time [us]")
    ax.set_ylabel("pressure [MPa]")
    ax2 = ax.twinx()
    ax2.plot(t_us, series["R"] * 1e6, color="tab:red", label="radius")
    ax2.set_ylabel("bubble radius [um]", color="tab:red")
    lines = ax.get_lines() + ax2.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], loc="upper right")
    ax.set_title(title)
    return save_figure(fig, path)
