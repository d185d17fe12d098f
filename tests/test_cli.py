"""End-to-end CLI: every output file, restart equals the uninterrupted run, bad input exits 2."""
from __future__ import annotations

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from gpucav.cli import main

BUBBLE_CASES = ["fig02_spherical_bubble", "rayleigh_collapse"]


def _run(args):
    return main(["run", *args, "--no-progress"])


@pytest.mark.parametrize("name", BUBBLE_CASES)
def test_run_writes_every_output(tmp_path, name):
    out = tmp_path / "o"
    assert _run([name, "--device", "cpu", "--out", str(out), "--set", "output.samples=80"]) == 0
    for f in ["case.json", "summary.json", "series.h5", "bubble_R_p.png", "checkpoints/final.h5"]:
        assert (out / f).is_file(), f
    meta = json.loads((out / "case.json").read_text())
    assert meta["case"]["name"] == name and meta["run"]["device"]["kind"] == "cpu"
    assert "git" in meta["run"] and "warp-lang" in meta["run"]["versions"]
    summary = json.loads((out / "summary.json").read_text())
    assert all(set(v) == {"value", "unit"} for v in summary.values())
    with h5py.File(out / "series.h5") as f:
        assert f["t"].shape == (80,) and f["R"].attrs["unit"] == "m"
    assert not list(out.rglob(".*"))  # no temporary files left behind


def test_fig02_summary_matches_paper(tmp_path):
    out = tmp_path / "o"
    assert _run(["fig02_spherical_bubble", "--device", "cpu", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert abs(s["R_max"]["value"] / 27e-6 - 1) < 0.05
    assert 0.010e6 <= s["p_gas_at_R_max"]["value"] <= 0.025e6


def test_rayleigh_case_ratio(tmp_path):
    out = tmp_path / "o"
    assert _run(["rayleigh_collapse", "--device", "cpu", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["t_collapse_over_t_rayleigh"]["value"] == pytest.approx(1.0, abs=2e-6)


def test_restart_reproduces_uninterrupted_run(tmp_path):
    full, part = tmp_path / "full", tmp_path / "part"
    args = ["fig02_spherical_bubble", "--device", "cpu", "--set", "output.samples=120",
            "--set", "output.checkpoints=3"]
    assert _run([*args, "--out", str(full)]) == 0
    ckpt = full / "checkpoints" / "ckpt_0002.h5"
    assert _run([*args, "--out", str(part), "--restart", str(ckpt)]) == 0
    a, b = (json.loads((d / "summary.json").read_text()) for d in (full, part))
    assert a == b  # bit-identical: pieces are integrated independently between events
    with h5py.File(full / "series.h5") as fa, h5py.File(part / "series.h5") as fb:
        np.testing.assert_array_equal(fa["R"][()], fb["R"][()])


def _bad(capsys, args, *needles):
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2, err
    for n in needles:
        assert n in err, err
    return err


def test_bad_inputs_exit_2_and_write_nothing(tmp_path, capsys):
    out = tmp_path / "never"
    base = ["run", "fig02_spherical_bubble", "--device", "cpu", "--out", str(out)]
    _bad(capsys, base + ["--set", "bubble.R00=1"], "bubble.R00", "did you mean 'R0'")  # unknown field
    _bad(capsys, base + ["--set", "bubble.R0=abc"], "bubble.R0", "expected a number")  # wrong type
    _bad(capsys, base + ["--set", "bubble.R0=-1"], "bubble.R0", "> 0")  # out of range
    _bad(capsys, base + ["--set", "bubble.model=foo"], "bubble.model", "keller_herring")  # bad enum
    _bad(capsys, ["run", "no_such_case", "--out", str(out)], "case", "not found")  # missing case
    _bad(capsys, base[:-2] + ["--out", str(out), "--restart", str(tmp_path / "x.h5")], "--restart")
    _bad(capsys, ["run", "fig02_spherical_bubble", "--device", "tpu", "--out", str(out)], "--device")
    assert not out.exists()


def test_restart_of_other_case_is_refused(tmp_path, capsys):
    a = tmp_path / "a"
    assert _run(["fig02_spherical_bubble", "--device", "cpu", "--out", str(a), "--set", "output.samples=20"]) == 0
    _bad(capsys, ["run", "fig02_spherical_bubble", "--device", "cpu", "--out", str(tmp_path / "b"),
                  "--set", "bubble.R0=2e-5", "--restart", str(a / "checkpoints" / "final.h5")],
         "restart", "bubble.R0")


def test_console_script_list_and_info():
    r = subprocess.run([sys.executable, "-m", "gpucav.cli", "list"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "fig02_spherical_bubble" in r.stdout
    r = subprocess.run([sys.executable, "-m", "gpucav.cli", "info"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "selected" in r.stdout and "warp" in r.stdout


def test_case_parameters_reach_make_case(capsys):
    """--param passes a make_case keyword (here fig07's start) and is type-checked against its default;
    an unknown name or a value make_case refuses is a bad input (exit 2) naming the parameter."""
    from gpucav import cases

    mod = cases.load_module("fig07_strong_collapse_wall")
    assert cases.case_parameters(mod) == {"start": "bem_handoff"}
    assert cases.parse_params(mod, ["start=stand_in"]) == {"start": "stand_in"}
    case = cases.build("fig07_strong_collapse_wall", params=["start=stand_in"])
    assert case.bem is None  # the stand-in variant: fluid only
    case = cases.build("fig07_strong_collapse_wall")
    assert case.bem is not None and case.bem.handoff_to_fluid  # the default starts from the BEM
    _bad(capsys, ["run", "fig07_strong_collapse_wall", "--param", "strat=x"], "--param strat", "did you mean 'start'")
    _bad(capsys, ["run", "fig07_strong_collapse_wall", "--param", "start=sphere"], "--param", "start")


def test_wall_limit_checkpoints_and_restart_finishes_the_same_run(tmp_path, capsys, monkeypatch):
    # A fake wall clock that advances 1 s per reading: --wall-limit 3.5 stops the loop after exactly 3 steps
    # (deterministic, whatever the machine's speed).  Exit code 4, a message naming the checkpoint, and a
    # restart from it gives the uninterrupted run's summary and series bit for bit.
    import itertools

    import gpucav.simulation as simulation

    args = ["fig02_spherical_bubble", "--device", "cpu", "--set", "output.samples=60"]
    full, part = tmp_path / "full", tmp_path / "part"
    assert _run([*args, "--out", str(full)]) == 0
    ticks = itertools.count()
    monkeypatch.setattr(simulation.time, "monotonic", lambda: float(next(ticks)))
    assert _run([*args, "--out", str(part), "--wall-limit", "3.5"]) == 4
    err = capsys.readouterr().err
    ckpt = part / "checkpoints" / "wall_limit.h5"
    assert "wall-clock limit" in err and str(ckpt) in err and "--restart" in err
    assert not (part / "summary.json").exists()
    from gpucav.io import h5
    state, _ = h5.read_checkpoint(ckpt)
    assert int(state["sim/step"]) == 3
    with h5py.File(full / "series.h5") as fa, h5py.File(part / "series.h5") as fb:  # the series so far is kept
        n = len(fb["R"])
        assert 1 <= n < len(fa["R"])
        np.testing.assert_array_equal(fa["R"][:n], fb["R"][()])
    monkeypatch.undo()
    assert _run([*args, "--out", str(part), "--restart", str(ckpt)]) == 0
    a, b = (json.loads((d / "summary.json").read_text()) for d in (full, part))
    assert a == b
    # case.json of the chained run keeps the first segment (where it stopped) beside the last one's record
    meta = json.loads((part / "case.json").read_text())
    (seg,) = meta["segments"]
    assert seg["stopped"] == "wall_limit" and seg["step_stop"] == 3 and "restarted_from" not in seg
    assert meta["run"]["step_start"] == 3 and meta["run"]["stopped"] == "finished"
    assert meta["run"]["step_stop"] == a["steps"]["value"] and meta["run"]["t_start"] == seg["t_stop"]
    with h5py.File(full / "series.h5") as fa, h5py.File(part / "series.h5") as fb:
        np.testing.assert_array_equal(fa["R"][()], fb["R"][()])
    _bad(capsys, ["run", *args, "--out", str(tmp_path / "never"), "--wall-limit", "-1"], "--wall-limit")


def test_vtk_frames_without_pyvista_is_refused_before_running(tmp_path, capsys, monkeypatch):
    # The GPU machine has no pyvista: a 3D jet ran 20 s and then died at its first VTK frame.  Now the run is
    # refused up front (exit 2, the field named, nothing written).
    import gpucav.runner as runner

    real = runner.importlib.util.find_spec
    monkeypatch.setattr(runner.importlib.util, "find_spec", lambda name, *a: None if name == "pyvista" else real(name, *a))
    out = tmp_path / "never"
    _bad(capsys, ["run", "sod", "--device", "cpu", "--out", str(out), "--set", "output.vtk_frames=2"],
         "output.vtk_frames", "pyvista")
    assert not out.exists()
    # a case without VTK-writing modules (the spherical-bubble ODE) still runs
    assert _run(["fig02_spherical_bubble", "--device", "cpu", "--out", str(out), "--set", "output.vtk_frames=2",
                 "--set", "output.samples=20"]) == 0


def test_one_dimensional_wall_run_and_restart_from_an_older_checkpoint(tmp_path, capsys):
    # (1) a 1D fluid with a wall maps a one-face wall: its centre is (0, 0) (session 8's centre index first
    # crashed there).  (2) A checkpoint written before a case field existed restarts: the missing field counts
    # as holding its default; a real difference is still refused.
    import h5py as _h5

    out = tmp_path / "w"
    args = ["sod", "--device", "cpu", "--set", "fluid.boundaries.x_hi=wall", "--set", "output.samples=5",
            "--set", "output.checkpoints=1", "--set", "output.plots=false"]
    assert _run([*args, "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["peak_wall_center_pressure"]["value"] > 0
    ckpt = out / "checkpoints" / "ckpt_0001.h5"
    with _h5.File(ckpt, "r+") as f:  # as if written before fluid.relaxation_energy existed
        case = json.loads(f.attrs["case"])
        assert case["fluid"].pop("relaxation_energy") == "frozen"
        f.attrs["case"] = json.dumps(case)
    assert _run([*args, "--out", str(tmp_path / "r"), "--restart", str(ckpt)]) == 0
    a, b = (json.loads((d / "summary.json").read_text()) for d in (out, tmp_path / "r"))
    assert a == b
    _bad(capsys, ["run", *args, "--out", str(tmp_path / "never"), "--set", "fluid.relaxation_energy=relaxed",
                  "--restart", str(ckpt)], "restart", "fluid.relaxation_energy")


def test_restart_with_a_new_t_end_respaces_the_samples_without_a_burst(tmp_path):
    # t_end may change on restart (a restart-free field).  The samples after the restart follow the new
    # schedule; the ones it puts before the restart time are skipped.  Before the fix, a shorter t_end fired
    # every such sample at once at the restart time (23 copies of one time in a 3D jet run's series).
    args = ["fig02_spherical_bubble", "--device", "cpu", "--set", "output.samples=41",
            "--set", "output.checkpoints=3"]
    full, part = tmp_path / "full", tmp_path / "part"
    assert _run([*args, "--out", str(full)]) == 0
    t_end = json.loads((full / "case.json").read_text())["case"]["time"]["t_end"]
    ckpt = full / "checkpoints" / "ckpt_0002.h5"  # at t_end / 2, after sample 20
    new_end = 0.8 * t_end
    assert _run([*args, "--out", str(part), "--restart", str(ckpt), "--set", f"time.t_end={new_end!r}"]) == 0
    with h5py.File(part / "series.h5") as f:
        t = f["t"][()]
    assert np.all(np.diff(t) > 0), "a sample time repeats"
    old = t_end * np.arange(21) / 40  # samples 0..20 of the checkpoint's schedule (up to t_end / 2)
    new = new_end * np.arange(26, 41) / 40  # the new schedule's samples after t_end / 2 = 25 / 40 of new_end
    np.testing.assert_allclose(t, np.concatenate([old, new]), rtol=1e-12, atol=0)
