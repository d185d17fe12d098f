"""Runs one Case into an output directory: case.json, series.h5, summary.json,
VTK (+ .pvd per stream), PNG plots and HDF5 checkpoints; restart from one."""
from __future__ import annotations

import importlib.util
import json
import logging
import math
import subprocess
import time
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from . import __version__, parallel
from .config import Case
from .fluid import prolong
from .grid import Grid
from .io import atomic, h5
from .io.vtk import PvdWriter
from .report import cleaning_report
from .schema import ConfigError
from .contracts import BlowUp, WallLimit
from .simulation import Simulation, build_simulation

log = logging.getLogger(__name__)

# fields that may differ between a checkpoint's case and the restarted case
_RESTART_FREE = {"time.t_end", "time.max_steps", "output.plots", "description"}


@dataclass
class RunResult:
    out_dir: Path
    summary: dict[str, dict]
    sim: Simulation
    report: str | None = None  # the cleaning report's text (fluid.report = 'cleaning'), also in report.md


def git_hash() -> str | None:
    """The short commit of the clone gpucav runs from (editable install or source tree), "unknown" when
    git cannot tell; None for an installed wheel (no clone around it: a git repository that merely
    contains site-packages is not ours)."""
    root = Path(__file__).resolve().parents[1]
    if not ((root / ".git").exists() and (root / "pyproject.toml").is_file()):
        return None
    try:
        return subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=5).stdout.strip() or "unknown"
    except Exception:
        return "unknown"


def version_string() -> str:
    """``gpucav 0.1.0`` and, in a clone, ``(git abc1234)``: what ``gpucav --version`` prints."""
    g = git_hash()
    return f"gpucav {__version__}" + (f" (git {g})" if g else "")


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flat(v, key + "."))
        else:
            out[key] = v
    return out


def _earlier_segments(path: Path) -> list[dict]:
    """The run records already in ``path`` (the case.json a restart into the same folder replaces): its
    ``segments`` and its ``run`` (with ``t_end_case``, the t_end that segment asked for; ``t_stop`` /
    ``step_stop`` where it ended); [] when there is none or it does not parse."""
    try:
        old = json.loads(path.read_text())
        run = dict(old["run"], t_end_case=old["case"]["time"]["t_end"])
    except (OSError, ValueError, KeyError, TypeError):
        return []
    return [*old.get("segments", []), run]


def check_restart_compatible(case: Case, saved: dict) -> None:
    """ConfigError unless ``case`` equals the checkpoint's ``saved`` case outside _RESTART_FREE.  A field added
    after the checkpoint was written counts as holding its default there (the saved case is rebuilt through
    Case.from_dict); a saved case that no longer parses is compared as stored."""
    now = _flat(case.to_dict())
    try:
        then = _flat(Case.from_dict(saved).to_dict())
    except ConfigError:
        then = _flat(saved)
    diff = sorted(k for k in set(now) | set(then) if k not in _RESTART_FREE and now.get(k) != then.get(k))
    if diff:
        raise ConfigError(f"restart: the checkpoint was written by a different case; fields differ: {', '.join(diff)}")


#: modules whose state cannot start from another grid's checkpoint (--init-from): only the fluid can
_NOT_INITIALISABLE = ("nuclei", "particles", "coating", "bem", "bubble")


def init_source(case: Case, path: str | Path) -> prolong.SourceState:
    """The fluid state of checkpoint ``path`` for ``case`` to start from (--init-from), after every check:
    ConfigError naming the field when the checkpoint cannot serve (see gpucav/fluid/prolong.py)."""
    try:
        state, saved = h5.read_checkpoint(path)
    except (OSError, ValueError, KeyError) as e:
        raise ConfigError(f"--init-from: cannot read checkpoint {path}: {e}") from None
    try:
        src_case = Case.from_dict(saved)
    except ConfigError as e:
        raise ConfigError(f"--init-from: the checkpoint's case does not parse with this gpucav: {e}") from None
    if parallel.world() is not None:
        raise ConfigError("--init-from: not supported on several MPI ranks yet; start on one rank, then restart "
                          "its checkpoint on several")
    for name in _NOT_INITIALISABLE:
        for who, c in (("the checkpoint's case", src_case), ("this case", case)):
            if getattr(c, name, None) is not None:
                raise ConfigError(f"--init-from: {who} has the {name} module, whose state cannot start from "
                                  "another run's checkpoint yet (only the fluid's can)")
    if case.fluid is None or src_case.fluid is None:
        who = "this case" if case.fluid is None else "the checkpoint's case"
        raise ConfigError(f"--init-from: {who} has no fluid (fluid is null)")
    try:
        src = prolong.source_state(state, src_case.fluid)
    except ValueError as e:
        raise ConfigError(f"--init-from: {path}: {e}") from None
    dst_grid = Grid.from_axes(case.fluid.axes, case.fluid.geometry.value, halo=0)
    src.warnings = prolong.check_compatible(case.fluid, src_case.fluid, src.grid, dst_grid)
    for w in src.warnings:
        log.warning("--init-from: %s", w)
    if not src.t < case.time.t_end * (1.0 - 1e-12):
        raise ConfigError(f"time.t_end: {case.time.t_end:.6g} s is not later than the checkpoint's time "
                          f"{src.t:.6g} s (--init-from continues from there)")
    after = case.fluid.probes.average_after
    if after is not None and after < src.t:
        log.warning("--init-from: probes.average_after = %.6g s is before the checkpoint's time %.6g s: the "
                    "averages cover [%.6g s, t_end] only (the source grid's are not carried)", after, src.t, src.t)
    return src


def run_case(case: Case, out_dir: str | Path, device, *, restart: str | Path | None = None,
             progress: bool = True, wall_limit: float | None = None, init_from: str | Path | None = None) -> RunResult:
    """Run ``case`` (already validated) and write every output into ``out_dir``.

    ``wall_limit`` [s]: stop between two steps once this much wall clock has passed, write
    ``checkpoints/wall_limit.h5`` and raise WallLimit (restart from it to go on).
    ``init_from``: a checkpoint of another run of this geometry, possibly on another grid (a coarse spin-up):
    its fluid state interpolated onto this case's grid and its time t start this run (gpucav/fluid/prolong.py)."""
    state = None
    source = None
    if init_from is not None:
        if restart is not None:
            raise ConfigError("--init-from: cannot be combined with --restart (a restart continues its own run)")
        source = init_source(case, init_from)
    writes_vtk = any(getattr(case, name, None) is not None for name in ("fluid", "bem", "nuclei", "particles", "coating"))
    if case.output.vtk_frames > 0 and writes_vtk and importlib.util.find_spec("pyvista") is None:
        raise ConfigError("output.vtk_frames: VTK output needs pyvista, which is not installed here "
                          "(install it, or set output.vtk_frames=0)")
    if restart is not None:
        try:
            state, saved_case = h5.read_checkpoint(restart)
        except (OSError, ValueError, KeyError) as e:
            raise ConfigError(f"restart: cannot read checkpoint {restart}: {e}") from None
        check_restart_compatible(case, saved_case)
    out = Path(out_dir)
    comm = parallel.world()  # None unless started by mpirun with more than one rank
    root = comm is None or comm.Get_rank() == 0
    sim = build_simulation(case, device)
    if state is not None:
        sim.load_state_dict(state)
    if source is not None:
        try:
            prolong.init_fluid(sim.fluid, source)
        except ValueError as e:
            raise ConfigError(f"--init-from: {init_from}: {e}") from None
        sim.t, sim.step_count = source.t, 0
        sim.events.resume_after(sim.t, 1e-12 * max(case.time.t_end, 1e-30))
    out.mkdir(parents=True, exist_ok=True)
    if comm is not None:  # every rank writes its checkpoint piece there
        (out / "checkpoints").mkdir(exist_ok=True)

    def checkpoint(path: Path) -> Path:
        if comm is None:
            return h5.write_checkpoint(path, sim.state_dict(), case.to_dict())
        return h5.write_checkpoint_pieces(path, sim.state_dict(), case.to_dict(), comm)

    meta = {"gpucav": __version__, "git": git_hash(), "device": {"kind": device.kind.value, "name": device.name},
            "versions": _versions(), "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    if restart is not None:
        meta["restarted_from"] = str(restart)
        meta["t_start"], meta["step_start"] = sim.t, sim.step_count
    if source is not None:
        meta["init_from"] = {"checkpoint": str(init_from), "t": source.t, "step": source.step,
                             "cells": list(source.grid.cells), "warnings": source.warnings}
        meta["t_start"], meta["step_start"] = sim.t, 0
    if comm is not None:
        meta["mpi_ranks"] = comm.Get_size()
    if root:
        record = {"case": case.to_dict(), "run": meta}
        earlier = _earlier_segments(out / "case.json") if restart is not None else []
        if earlier:  # a chained run into the same folder: keep every segment's device, commit and t_end
            record["segments"] = earlier
        atomic.write_json(out / "case.json", record)

    def stamp_stop(how: str) -> None:  # where this segment ended, for a later restart's segments list
        if root:
            meta.update(stopped=how, t_stop=sim.t, step_stop=sim.step_count)
            atomic.write_json(out / "case.json", record)

    pvd = PvdWriter(out)
    if restart is not None:
        pvd.scan_existing()

    def on_vtk(s: Simulation, frame: int) -> None:
        for m in s.modules:
            fn = getattr(m, "vtk_datasets", None)
            if fn is not None:
                pieces = getattr(m, "distributed_streams", ())
                for stream, ds in fn(s.t).items():
                    if comm is not None and stream in pieces:
                        pvd.add_pieces(stream, frame, s.t, ds, comm)  # one piece per rank + a .pvtr master
                    elif root:
                        pvd.add(stream, frame, s.t, ds)

    def on_checkpoint(s: Simulation, k: int) -> None:
        checkpoint(out / "checkpoints" / f"ckpt_{k:04d}.h5")

    sim.on_vtk, sim.on_checkpoint = on_vtk, on_checkpoint
    sim.wall_limit = wall_limit
    bar = _progress(case.time.t_end, sim.t) if progress and root else None
    if bar is not None:
        sim.on_progress = bar.update_to

    def partial_series() -> None:
        # a run stopped early still leaves its series so far in series.h5 (rewritten whole by the run that
        # finishes it from the checkpoint): a chained GPU run cut later, or a blow-up, keeps what it sampled
        if root:
            try:
                h5.write_series(out / "series.h5", sim.series_arrays(), sim.units)
            except Exception:  # never mask the stop itself
                log.exception("could not write the series so far")

    try:
        sim.advance()
    except BlowUp as e:
        e.checkpoint = str(checkpoint(out / "checkpoints" / "blowup.h5"))
        stamp_stop("blowup")
        partial_series()
        raise
    except WallLimit as e:
        e.checkpoint = str(checkpoint(out / "checkpoints" / "wall_limit.h5"))
        stamp_stop("wall_limit")
        partial_series()
        raise
    except Exception as e:
        if comm is not None and not isinstance(e, ConfigError):
            # an error on some ranks only would leave the others waiting in their next collective call:
            # stop the whole job (BlowUp and ConfigError are raised by every rank together)
            log.exception("rank %d: %s; aborting all ranks", comm.Get_rank(), e)
            comm.Abort(1)
        raise
    finally:
        if bar is not None:
            bar.close()
    checkpoint(out / "checkpoints" / "final.h5")
    stamp_stop("finished")
    series = sim.series_arrays()
    summary = {k: {"value": _num(v), "unit": u} for k, (v, u) in sim.summary().items()}  # collective under MPI
    for m in sim.modules:  # collective gathers the plots below need, so that only rank 0 has to draw
        getattr(m, "sync_outputs", lambda: None)()
    if not root:
        return RunResult(out, summary, sim, None)
    h5.write_series(out / "series.h5", series, sim.units)
    atomic.write_json(out / "summary.json", summary)
    if case.output.plots:
        for m in sim.modules:
            fn = getattr(m, "plots", None)
            if fn is not None:
                fn(out, series)
    text = None
    if case.fluid is not None and case.fluid.report.value == "cleaning" and sim.particles is not None \
            and sim.coating is not None:
        text = cleaning_report(out, sim, summary, series, plots=case.output.plots)
    return RunResult(out, summary, sim, text)


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


def _versions() -> dict[str, str]:
    out = {}
    for pkg in ("warp-lang", "taichi", "numpy", "scipy", "h5py", "pyvista"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "missing"
    return out


class _Bar:
    """tqdm over simulated time; shown only for runs longer than ~2 s."""

    def __init__(self, t_end: float, t0: float):
        from tqdm import tqdm

        self.t_end = t_end
        self.bar = tqdm(total=1000, initial=int(1000 * t0 / t_end), delay=2.0, unit="‰", leave=False,
                        bar_format="{l_bar}{bar}| [{elapsed}<{remaining}]")
        self.last = self.bar.n

    def update_to(self, t: float) -> None:
        n = int(1000 * t / self.t_end)
        if n > self.last:
            self.bar.set_description_str(f"t={t:.3e} s", refresh=False)  # ({postfix} would print "t=, ...")
            self.bar.update(n - self.last)
            self.last = n

    def close(self) -> None:
        self.bar.close()


def _progress(t_end: float, t0: float):
    try:
        return _Bar(t_end, t0)
    except Exception:  # no tqdm: run silently
        return None
