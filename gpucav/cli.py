"""Command line: ``gpucav run | sweep | show | list | bench | info``.

Exit codes: 0 success, 2 bad input (nothing written), 3 the run blew up
(a checkpoint is written; for a sweep: some point blew up or failed, the others ran
and the table is written), 1 anything unexpected.
"""
from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

from . import cases
from .contracts import BlowUp, WallLimit
from .device import DeviceError, DeviceKind, info, select
from .io.atomic import write_json
from .runner import run_case, version_string
from .schema import ConfigError, flat_paths
from .sweep import run_sweep

EXIT_BAD_INPUT = 2
EXIT_BLOWUP = 3
EXIT_WALL_LIMIT = 4  # stopped at --wall-limit with a checkpoint: not finished, not failed

#: benchmark name -> the module whose run_bench(device, **kw) it calls (imported only when asked for)
BENCHES = {"fluid": "gpucav.fluid.bench", "coating": "gpucav.coating.bench", "nuclei": "gpucav.benches.nuclei",
           "coupled": "gpucav.benches.coupled",
           "bem": "gpucav.bem.bench", "particles": "gpucav.benches.particles"}


class _Version(argparse.Action):
    """--version, computed only when asked (the git call costs a subprocess)."""

    def __init__(self, option_strings, dest, **kw):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        print(version_string())
        parser.exit()


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="gpucav", description="Cavitation surface-cleaning simulator.")
    p.add_argument("--version", action=_Version, help="print the version (and, in a clone, the git commit)")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a case")
    r.add_argument("case", help="case name (see `gpucav list`) or path to a case .py file")
    r.add_argument("--device", default="auto", help="auto | cpu | cuda (default: cuda when present)")
    r.add_argument("--out", default=None, help="output directory (default: runs/CASE)")
    r.add_argument("--set", dest="sets", action="append", default=[], metavar="a.b=value",
                   help="override a case field (repeatable), e.g. --set bubble.R0=5e-6")
    r.add_argument("--param", dest="params", action="append", default=[], metavar="name=value",
                   help="a parameter of the case file's make_case (repeatable), e.g. --param start=bem_handoff; "
                        "`gpucav list -v` shows them")
    r.add_argument("--restart", default=None, metavar="CHECKPOINT", help="continue from an HDF5 checkpoint")
    r.add_argument("--init-from", default=None, metavar="CHECKPOINT",
                   help="start from another run's checkpoint of the same geometry, possibly on another grid (a coarse "
                        "spin-up): its fluid state interpolated onto this grid and its time t (fluid-only cases)")
    r.add_argument("--wall-limit", type=float, default=None, metavar="SECONDS",
                   help="stop between two steps after SECONDS of wall clock (counted from the first step; start-up and the "
                        "checkpoint write come on top), write checkpoints/wall_limit.h5 and "
                        f"exit with code {EXIT_WALL_LIMIT}; --restart from it continues the run (batch-queue chaining)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.add_argument("-v", "--verbose", action="store_true")
    sw = sub.add_parser("sweep", help="a parameter study: the cartesian product of --grid values, one run per point",
                        description="Each point runs into DIR/point_XXXX (resumable: a point with a summary.json is "
                                    "skipped); DIR/sweep.csv and sweep.h5 tabulate every point's summary, and "
                                    "DIR/sweep_map_KEY.png maps --map KEY when two grid keys are numeric.")
    sw.add_argument("case", help="case name (see `gpucav list`) or path to a case .py file")
    sw.add_argument("--grid", dest="grid", action="append", default=[], metavar="key=v1,v2,...",
                    help="a grid axis (repeatable; the first varies slowest): a --set path "
                         "(--grid bubble.R0=5e-6,1e-5) or param:NAME for a make_case parameter "
                         "(--grid param:standoff=0.5,1.0); commas inside [...] do not split")
    sw.add_argument("--set", dest="sets", action="append", default=[], metavar="a.b=value",
                    help="override a case field for every point (repeatable)")
    sw.add_argument("--param", dest="params", action="append", default=[], metavar="name=value",
                    help="a make_case parameter for every point (repeatable)")
    sw.add_argument("--workers", type=int, default=None,
                    help="worker processes (default: one per GPU on CUDA, each seeing its own CUDA_VISIBLE_DEVICES; "
                         "1 on the CPU, which runs in this process)")
    sw.add_argument("--out", default=None, help="sweep directory (default: runs/CASE_sweep)")
    sw.add_argument("--device", default="auto", help="auto | cpu | cuda (default: cuda when present)")
    sw.add_argument("--map", dest="map_key", default=None, metavar="KEY[,KEY...]",
                    help="the summary key(s) mapped over the two numeric grid keys, one panel each "
                         "(default: the first summary key)")
    sw.add_argument("-v", "--verbose", action="store_true")
    sh = sub.add_parser("show", help="print the resolved case (after --set / --param) as dotted --set paths")
    sh.add_argument("case", help="case name or path to a case .py file")
    sh.add_argument("--set", dest="sets", action="append", default=[], metavar="a.b=value")
    sh.add_argument("--param", dest="params", action="append", default=[], metavar="name=value")
    sh.add_argument("--json", action="store_true", help="print the case as JSON instead")
    lp = sub.add_parser("list", help="list the cases with one-line descriptions")
    lp.add_argument("-v", "--verbose", action="store_true", help="also the case parameters (--param) and defaults")
    b = sub.add_parser("bench", help="benchmarks (grind time, particle-steps/s)")
    b.add_argument("what", help=" | ".join(BENCHES))
    b.add_argument("--device", default="auto")
    b.add_argument("--arg", dest="args", action="append", default=[], metavar="key=value",
                   help="benchmark option (repeatable), e.g. --arg n=256")
    b.add_argument("--json", default=None, help="also write the result to this JSON file")
    sub.add_parser("info", help="versions, devices, and which device would be used")
    return p


def _bad(msg: str) -> int:
    print(f"gpucav: error: {msg}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _select_device(kind: str):
    allowed = [k.value for k in DeviceKind]
    if kind not in allowed:
        raise ConfigError(f"--device: {kind!r} is not allowed; allowed: {', '.join(allowed)}")
    try:
        return select(kind)
    except DeviceError as e:
        raise ConfigError(str(e)) from None


def _problems(e: ConfigError) -> str:
    return "invalid case:\n  " + "\n  ".join(e.problems) if len(e.problems) > 1 else e.problems[0]


def cmd_run(a) -> int:
    try:
        overrides = cases.parse_sets(a.sets)
        case = cases.build(a.case, overrides, a.params)
        if a.restart is not None and not Path(a.restart).is_file():
            raise ConfigError(f"--restart: no such checkpoint file: {a.restart}")
        if a.init_from is not None and not Path(a.init_from).is_file():
            raise ConfigError(f"--init-from: no such checkpoint file: {a.init_from}")
        if a.wall_limit is not None and not a.wall_limit >= 0:
            raise ConfigError(f"--wall-limit: must be a number of seconds >= 0, got {a.wall_limit}")
        device = _select_device(a.device)
    except ConfigError as e:
        return _bad(_problems(e))
    out = Path(a.out) if a.out else Path("runs") / case.name
    try:
        res = run_case(case, out, device, restart=a.restart, progress=not a.no_progress, wall_limit=a.wall_limit,
                       init_from=a.init_from)
    except ConfigError as e:
        return _bad("; ".join(e.problems))
    except BlowUp as e:
        print(f"gpucav: run stopped: {e}; checkpoint: {e.checkpoint}", file=sys.stderr)
        return EXIT_BLOWUP
    except WallLimit as e:
        print(f"gpucav: {e}; checkpoint: {e.checkpoint}\n  continue with the same arguments plus "
              f"--restart {e.checkpoint}", file=sys.stderr)
        return EXIT_WALL_LIMIT
    width = max((len(k) for k in res.summary), default=0)
    print(f"{case.name}: outputs in {out}")
    for k, v in res.summary.items():
        val = "nan" if v["value"] is None else f"{v['value']:.6g}"
        print(f"  {k:<{width}}  {val} {v['unit']}")
    if res.report:
        print("\n" + res.report, end="")
    return 0


def cmd_sweep(a) -> int:
    try:
        res = run_sweep(a.case, a.grid, sets=a.sets, params=a.params, out_dir=a.out, device=a.device,
                        workers=a.workers, map_key=a.map_key)
    except ConfigError as e:
        return _bad(_problems(e))
    print(f"{len(res.rows)} points: {res.ran} run, {res.skipped} already done, {res.failed} failed; "
          + ", ".join(str(f) for f in res.files))
    if res.map_note:
        print(res.map_note)
    return EXIT_BLOWUP if res.failed else 0


def cmd_show(a) -> int:
    """The resolved case, one ``path = value`` line per field (the paths --set accepts)."""
    try:
        case = cases.build(a.case, cases.parse_sets(a.sets), a.params)
    except ConfigError as e:
        return _bad(_problems(e))
    if a.json:
        print(json.dumps(case.to_dict(), indent=2, default=str))
        return 0
    for path, value in flat_paths(case):
        print(f"{path} = {json.dumps(value, default=str)}")
    return 0


def cmd_list(_a) -> int:
    items = cases.available()
    width = max((len(k) for k in items), default=0)
    for name, path in items.items():
        print(f"{name:<{width}}  {cases.describe(path)}")
        if getattr(_a, "verbose", False):
            try:
                params = cases.case_parameters(cases.load_module(str(path)))
            except Exception:  # a broken case file still lists
                params = {}
            for k, v in params.items():
                print(f"{'':<{width}}    --param {k}={v}")
    return 0


def cmd_bench(a) -> int:
    import importlib

    if a.what not in BENCHES:
        return _bad(f"bench: {a.what!r} is not a benchmark; allowed: {', '.join(BENCHES)}")
    try:
        device = _select_device(a.device)
        kwargs = {}
        for item in a.args:
            if "=" not in item:
                raise ConfigError(f"--arg: expected key=value, got {item!r}")
            k, v = item.split("=", 1)
            try:
                kwargs[k] = json.loads(v)
            except ValueError:
                kwargs[k] = v
        try:
            mod = importlib.import_module(BENCHES[a.what])
        except ModuleNotFoundError:
            raise ConfigError(f"bench: the {a.what} benchmark is not implemented yet") from None
        result = mod.run_bench(device, **kwargs)
    except (ConfigError, TypeError) as e:
        return _bad(str(e))
    print(json.dumps(result, indent=2, default=str))
    if a.json:
        write_json(a.json, result)
    return 0


def cmd_info(_a) -> int:
    for k, v in info().items():
        print(f"{k:>15}: {v}")
    return 0


def main(argv: list[str] | None = None) -> int:
    a = _parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if getattr(a, "verbose", False) else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    return {"run": cmd_run, "sweep": cmd_sweep, "show": cmd_show, "list": cmd_list, "bench": cmd_bench, "info": cmd_info}[a.command](a)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
