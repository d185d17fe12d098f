"""A restart with a changed t_end (a restart-free field) respaces the output schedule (Events.resume_after,
bd60b13), but VTK frames and periodic checkpoints are files named by their schedule index
(vtk/<stream>_<frame>.vtr, checkpoints/ckpt_<k>.h5): their counters must never move back, or a chained run into
the same folder with a longer t_end overwrites the earlier segment's frames and checkpoints (review-s9: with
t_end 0.02 -> 0.08 the sod restart at t = 0.01 wrote t = 0.02 / 0.04 over frames 1 / 2, which held t = 0.005 /
0.01).  Samples have no files (the series is appended), so they follow the new spacing.
"""
from __future__ import annotations

import re

import pytest

from gpucav.cli import main
from gpucav.simulation import Events


def test_longer_t_end_never_moves_the_file_counters_back():
    # the checkpoint schedule of t_end 1 (10 samples, 11 frames, 3 checkpoints), restarted at t = 0.5 with
    # t_end 4: samples follow the new spacing (next: 2, at 4 * 2 / 9 = 0.89), frames and checkpoints keep their
    # next index (frame 6 at t = 2.4, checkpoint 2 at t = 2; the new schedule alone would give 1 and 1)
    ev = Events(t_end=4.0, samples=10, vtk_frames=11, checkpoints=3, next_sample=5, next_vtk=6, next_checkpoint=2)
    assert ev.resume_after(0.5, 1e-12) == ["sample"]
    assert (ev.next_sample, ev.next_vtk, ev.next_checkpoint) == (2, 6, 2)
    # the checkpoint's own schedule: nothing moves, except the counter of the periodic checkpoint written at t
    ev = Events(t_end=1.0, samples=10, vtk_frames=11, checkpoints=3, next_sample=5, next_vtk=6, next_checkpoint=2)
    assert ev.resume_after(0.5, 1e-12) == ["checkpoint"]
    assert (ev.next_sample, ev.next_vtk, ev.next_checkpoint) == (5, 6, 3)
    # a shorter t_end moves them forward as before (no burst of overdue events at the restart time)
    ev = Events(t_end=0.5, samples=10, vtk_frames=11, checkpoints=3, next_sample=5, next_vtk=6, next_checkpoint=2)
    ev.resume_after(0.4, 1e-12)
    assert (ev.next_sample, ev.next_vtk, ev.next_checkpoint) == (8, 9, 4)


def _frames(pvd):
    return re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd.read_text())


def test_restart_with_a_longer_t_end_keeps_the_earlier_vtk_frames(tmp_path):
    """sod, t_end 0.02 with 5 frames (every 0.005); the first segment stops at t = 0.01 (restart from its
    ckpt_0002, copied aside), the second runs into the same folder to t_end 0.08: the first segment's frame files
    stay byte for byte, and the .pvd lists times that only increase."""
    pytest.importorskip("pyvista")  # VTK output (the GPU machine has none)
    args = ["run", "sod", "--device", "cpu", "--no-progress", "--set", "output.samples=3", "--set", "output.plots=false",
            "--set", "output.checkpoints=3", "--set", "output.vtk_frames=5", "--set", "time.t_end=0.02"]
    out = tmp_path / "run"
    assert main([*args, "--out", str(out)]) == 0
    src = tmp_path / "ckpt_0002.h5"  # t = 0.01, after frame 2
    src.write_bytes((out / "checkpoints" / "ckpt_0002.h5").read_bytes())
    for f in (out / "vtk").glob("fluid_0000[34].vtr"):  # what a segment stopped at t = 0.01 would not have
        f.unlink()
    before = {f.name: f.read_bytes() for f in (out / "vtk").glob("fluid_*.vtr")}
    assert sorted(before) == ["fluid_00000.vtr", "fluid_00001.vtr", "fluid_00002.vtr"]
    assert main([*args, "--set", "time.t_end=0.08", "--out", str(out), "--restart", str(src)]) == 0
    for name, data in before.items():
        assert (out / "vtk" / name).read_bytes() == data, f"{name} of the first segment was overwritten"
    t = [float(x) for x, _ in _frames(out / "fluid.pvd")]
    assert t[:3] == [0.0, 0.005, 0.01] and all(b > a for a, b in zip(t, t[1:])), t


def test_restart_from_a_periodic_checkpoint_with_a_longer_t_end_keeps_that_checkpoint(tmp_path):
    """sod, t_end 0.02 with 3 checkpoints (t = 0.005 / 0.01 / 0.015); restarted in place from ckpt_0002
    (t = 0.01) with t_end 0.04 (checkpoints at 0.01 / 0.02 / 0.03): the second segment writes ckpt_0003 at
    t = 0.03 and leaves ckpt_0002 at t = 0.01. Before the counter moved on ahead of the write, ckpt_0002's state
    pointed at index 2, and the second segment wrote its t = 0.02 state over its own source."""
    from gpucav.io import h5

    args = ["run", "sod", "--device", "cpu", "--no-progress", "--set", "output.samples=3", "--set",
            "output.plots=false", "--set", "output.checkpoints=3", "--set", "output.vtk_frames=0"]
    out = tmp_path / "run"
    assert main([*args, "--set", "time.t_end=0.02", "--out", str(out)]) == 0
    ck = out / "checkpoints"
    t_of = lambda name: float(h5.read_checkpoint(ck / name)[0]["sim/t"])  # noqa: E731
    assert t_of("ckpt_0002.h5") == pytest.approx(0.01, rel=1e-9)
    (ck / "ckpt_0003.h5").unlink()  # what a segment stopped at t = 0.01 would not have
    assert main([*args, "--set", "time.t_end=0.04", "--out", str(out), "--restart", str(ck / "ckpt_0002.h5")]) == 0
    assert t_of("ckpt_0002.h5") == pytest.approx(0.01, rel=1e-9)
    assert t_of("ckpt_0003.h5") == pytest.approx(0.03, rel=1e-9)
