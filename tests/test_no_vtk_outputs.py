"""Runs without VTK where pyvista is missing (the GPU machine): the plots still come, and the checkpoint-based
pictures (tools/fig13_nuclei_snapshots.py, tools/checkpoint_slices.py) replace the VTK-based ones.

* gpucav.io.snapshots.nuclei_snapshots without VTK frames returns None before importing pyvista (it imported
  pyvista first: a fig13 run with output.vtk_frames=0 on a machine without pyvista wrote summary.json and then
  stopped with ModuleNotFoundError in its plots, exit code 1, the later modules' plots not drawn);
* slow: a tiny 3D fig13 run through the CLI with pyvista hidden (exit 0, its PNGs), then both checkpoint tools
  on its checkpoints.
"""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from gpucav.io.snapshots import nuclei_snapshots

ROOT = Path(__file__).resolve().parents[1]


def _tool(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_nuclei_snapshots_without_frames_needs_no_pyvista(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyvista", None)  # `import pyvista` raises ImportError, as on the device
    assert nuclei_snapshots(tmp_path, tmp_path / "nuclei_snapshots.png") is None
    assert not (tmp_path / "nuclei_snapshots.png").exists()


@pytest.mark.slow
def test_fig13_3d_without_pyvista_and_the_checkpoint_pictures(tmp_path, monkeypatch, capsys):
    from gpucav.cli import main

    monkeypatch.setitem(sys.modules, "pyvista", None)
    out = tmp_path / "fig13"
    # 3D at 4 cells per D (32 x 32 x 20 per run), 1200 nuclei, 12 samples over 0.3 us: ~15 steps, 3 checkpoints + the final one
    rc = main(["run", "fig13_cavitating_jet", "--device", "cpu", "--no-progress", "--out", str(out),
               "--set", "output.vtk_frames=0", "--set", "output.checkpoints=3", "--set", "output.samples=12",
               "--param", "dim3=true", "--param", "cells_per_d=4", "--param", "half_width=4",
               "--param", "host_density=3e10", "--param", "t_flow=0.06", "--param", "rms_after=0.02",
               "--param", "events_after=0.03", "--param", "precision=float32"])
    assert rc == 0, capsys.readouterr().err
    for name in ("summary.json", "fig13_wall_center_pressure.png", "wall_event_maps.png", "wall_events.h5"):
        assert (out / name).is_file(), name
    assert not (out / "nuclei_snapshots.png").exists()  # no VTK frames: the checkpoint tool draws them instead
    snaps = _tool("fig13_nuclei_snapshots")
    assert len(snaps.checkpoints(out)) == 4  # ckpt_0001..0003 at t_end k / 4 and final.h5
    assert snaps.main([str(out), str(tmp_path / "nuclei.png"), "--device", "cpu"]) == 0
    assert (tmp_path / "nuclei.png").stat().st_size > 10_000
    slices = _tool("checkpoint_slices")
    assert slices.main([str(out), str(tmp_path / "slices.png"), "--device", "cpu", "--panels", "2"]) == 0
    assert (tmp_path / "slices.png").stat().st_size > 10_000
