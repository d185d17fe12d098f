"""gpucav sweep: a 2x2 grid of the Fig. 2 bubble over two worker processes equals the individual runs,
resumes without rerunning, refuses bad grid input before writing anything, records a failed point,
and gives each worker its own CUDA_VISIBLE_DEVICES."""
from __future__ import annotations

import csv
import json

import h5py
import pytest

from gpucav import pool, sweep
from gpucav.cli import main
from gpucav.contracts import BlowUp

CASE = "fig02_spherical_bubble"
# t_end = 6 us: every point of the grid passes its first maximum (R_max is in every summary)
BASE = ["--set", "time.t_end=6e-6", "--set", "output.plots=false", "--device", "cpu"]
GRID = ["--grid", "bubble.R0=5e-6,1e-5", "--grid", "driving.p1=5e4,1e5"]


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "s"
    rc = main(["sweep", CASE, *GRID, *BASE, "--workers", "2", "--out", str(out), "--map", "R_max"])
    assert rc == 0
    return out


def test_table_equals_individual_runs_and_grows_with_R0(swept, tmp_path):
    rows = _rows(swept / "sweep.csv")
    assert [r["point"] for r in rows] == ["0", "1", "2", "3"]
    assert [(r["bubble.R0"], r["driving.p1"]) for r in rows] == [("5e-6", "5e4"), ("5e-6", "1e5"),
                                                                 ("1e-5", "5e4"), ("1e-5", "1e5")]
    assert all(r["status"] == "ok" and r["message"] == "" for r in rows)
    for r in rows:
        # the same code path as `gpucav run`: the values agree exactly (the CSV writes repr(float))
        one = tmp_path / f"p{r['point']}"
        assert main(["run", CASE, *BASE, "--set", f"bubble.R0={r['bubble.R0']}",
                     "--set", f"driving.p1={r['driving.p1']}", "--out", str(one), "--no-progress"]) == 0
        single = json.loads((one / "summary.json").read_text())
        point = json.loads((swept / f"point_{int(r['point']):04d}" / "summary.json").read_text())
        assert point == single
        assert float(r["R_max"]) == single["R_max"]["value"]
        meta = json.loads((swept / f"point_{int(r['point']):04d}" / "case.json").read_text())
        assert meta["sweep"]["point"] == {"bubble.R0": r["bubble.R0"], "driving.p1": r["driving.p1"]}
        assert meta["case"]["bubble"]["R0"] == float(r["bubble.R0"])
    by = {(float(r["bubble.R0"]), float(r["driving.p1"])): float(r["R_max"]) for r in rows}
    for p1 in (5e4, 1e5):  # physics: a larger nucleus grows larger under the same pressure drop
        assert by[(1e-5, p1)] > by[(5e-6, p1)]
    with h5py.File(swept / "sweep.h5") as f:
        assert list(f["R_max"][()]) == [float(r["R_max"]) for r in rows]
        assert f["R_max"].attrs["unit"] == "m"
        assert list(f["bubble.R0"][()]) == [5e-6, 5e-6, 1e-5, 1e-5]
        assert json.loads(f.attrs["columns"])[:4] == ["point", "bubble.R0", "driving.p1", "status"]
    png = swept / "sweep_map_R_max.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(swept.rglob(".*"))  # no temporary files left behind


def test_resume_runs_nothing(swept, monkeypatch, capsys):
    stamps = {p: p.stat().st_mtime_ns for p in swept.glob("point_*/summary.json")}
    assert len(stamps) == 4

    def must_not_run(task):
        raise AssertionError(f"point {task['index']} was rerun")

    monkeypatch.setattr(sweep, "run_point", must_not_run)
    capsys.readouterr()
    assert main(["sweep", CASE, *GRID, *BASE, "--workers", "2", "--out", str(swept), "--map", "R_max"]) == 0
    assert "4 points: 0 run, 4 already done, 0 failed" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in swept.glob("point_*/summary.json")} == stamps
    assert len(_rows(swept / "sweep.csv")) == 4


def test_map_of_several_keys_draws_one_png(swept, capsys):
    """--map a,b: one PNG with a panel per key from the finished points; an unknown key draws nothing."""
    assert main(["sweep", CASE, *GRID, *BASE, "--out", str(swept), "--map", "R_max,t_R_max"]) == 0
    png = swept / "sweep_map_R_max+t_R_max.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    capsys.readouterr()
    assert main(["sweep", CASE, *GRID, *BASE, "--out", str(swept), "--map", "R_max,nope"]) == 0
    assert "no map: --map nope is not a summary key" in capsys.readouterr().out
    assert not (swept / "sweep_map_R_max+nope.png").exists()


def test_resume_refuses_a_folder_of_another_case(swept, capsys):
    before = (swept / "sweep.csv").read_bytes()
    assert main(["sweep", CASE, *GRID, *BASE, "--set", "bubble.polytropic_k=1.0", "--out", str(swept)]) == 2
    assert "fields differ: bubble.polytropic_k" in capsys.readouterr().err
    assert (swept / "sweep.csv").read_bytes() == before


@pytest.mark.parametrize("grid, named", [
    (["--grid", "bubble.R00=1e-6,2e-6"], "--grid bubble.R00"),       # unknown field
    (["--grid", "bubble.R0=1e-5,-1"], "--grid bubble.R0=-1"),        # out of range, only the bad value
    (["--grid", "param:nope=1"], "--grid param:nope"),               # not a make_case parameter
    (["--grid", "bubble.R0=1e-5,,2e-5"], "--grid bubble.R0"),        # empty value
    (["--grid", "bubble.R0=1e-5", "--set", "bubble.R0=2e-5"], "--grid bubble.R0"),  # given twice
])
def test_bad_grid_exits_2_and_writes_nothing(tmp_path, capsys, grid, named):
    out = tmp_path / "s"
    assert main(["sweep", CASE, *grid, "--grid", "driving.p1=5e4,1e5", "--device", "cpu", "--out", str(out)]) == 2
    assert named in capsys.readouterr().err
    assert not out.exists()


def test_a_failed_point_is_recorded_and_the_others_run(tmp_path, monkeypatch):
    real = sweep.run_case

    def blow_small(case, out_dir, device, **kw):
        if case.bubble.R0 == 5e-6:
            raise BlowUp("bubble", 7, 1e-6, "bubble", "test-made blow-up")
        return real(case, out_dir, device, **kw)

    monkeypatch.setattr(sweep, "run_case", blow_small)
    out = tmp_path / "s"
    assert main(["sweep", CASE, "--grid", "bubble.R0=5e-6,1e-5", *BASE, "--workers", "1", "--out", str(out)]) == 3
    rows = _rows(out / "sweep.csv")
    assert [r["status"] for r in rows] == ["blowup", "ok"]
    assert "test-made blow-up" in rows[0]["message"] and rows[0]["R_max"] == ""
    assert float(rows[1]["R_max"]) > 0
    assert not (out / "point_0000" / "summary.json").exists()  # so a resumed sweep retries it
    assert json.loads((out / "point_0000" / "case.json").read_text())["sweep"]["status"] == "blowup"


def test_each_worker_sees_its_own_gpu(tmp_path):
    assert pool.worker_slots(3, ["4", "7"]) == ["4", "7", "4"]
    assert pool.worker_slots(2, []) == [None, None]
    with pool.worker_pool(2, ["4", "7"]) as ex:
        # each task waits until both workers have checked in: the two tasks land on the two workers
        seen = [f.result(timeout=120) for f in [ex.submit(pool.worker_environment, str(tmp_path), 2)
                                                for _ in range(2)]]
    assert len({s["pid"] for s in seen}) == 2
    assert sorted(s["CUDA_VISIBLE_DEVICES"] for s in seen) == ["4", "7"]


def test_grid_values_split_outside_brackets():
    assert sweep.split_values("1,2,[3,4],'a,b'") == ["1", "2", "[3,4]", "'a,b'"]


@pytest.mark.gpu
def test_a_sweep_on_one_gpu_runs_its_workers_on_cuda(tmp_path, monkeypatch):
    """Issue 16's one-GPU check of the worker pool: with CUDA_VISIBLE_DEVICES = 0 two workers share the card, each
    point runs the Warp fluid on CUDA (sod, two CFL numbers), and each point's summary equals the same point run
    alone on CUDA (bitwise: the fluid kernels have no order-dependent float reduction; max is exact)."""
    monkeypatch.setenv("CUDA_VISIBLE_DEVICES", "0")
    base = ["--set", "output.plots=false", "--set", "output.vtk_frames=0", "--device", "cuda"]
    out = tmp_path / "s"
    assert main(["sweep", "sod", "--grid", "time.cfl=0.4,0.5", *base, "--workers", "2", "--out", str(out)]) == 0
    rows = _rows(out / "sweep.csv")
    assert [r["status"] for r in rows] == ["ok", "ok"]
    for r in rows:
        meta = json.loads((out / f"point_{int(r['point']):04d}" / "case.json").read_text())
        assert meta["run"]["device"]["kind"] == "cuda", meta["run"]
        one = tmp_path / f"p{r['point']}"
        assert main(["run", "sod", *base, "--set", f"time.cfl={r['time.cfl']}", "--out", str(one),
                     "--no-progress"]) == 0
        single = json.loads((one / "summary.json").read_text())
        point = json.loads((out / f"point_{int(r['point']):04d}" / "summary.json").read_text())
        assert point == single
    steps = [json.loads((out / f"point_{i:04d}" / "summary.json").read_text())["steps"]["value"] for i in (0, 1)]
    assert steps[0] > steps[1]  # the larger CFL takes fewer steps: the grid value reached the run
