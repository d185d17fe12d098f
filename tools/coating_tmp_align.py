#!/usr/bin/env python3
"""Are the coating kernels' cross-offload temporaries aligned?  (the 2D float64 CUDA_ERROR_MISALIGNED_ADDRESS)

Taichi runs a kernel as a serial part plus one task per top-level parallel loop; a local value made in the serial
part and read inside a loop is passed through Taichi's global temporary buffer.  Taichi 1.7.4 aligns a scalar
temporary to its size but appends a vector (TensorType) temporary at the running offset (offload.cpp,
allocate_global), so a float64 vector made after an odd number of 4-byte values sits at an offset = 4 mod 8: x86
does not mind, CUDA raises CUDA_ERROR_MISALIGNED_ADDRESS.  This tool compiles the kernels with print_ir in a child
process, reads every ``global tmp var (offset = N B)`` of each kernel's last IR (after scalarisation: the real
loads) and of its 'Offloaded:' IR, and flags each temporary whose offset is not a multiple of its element size.

Scopes: ``solver`` (default) runs one CoatingMPM sub-step (bonded bottom, slip side: every fold kernel), the affine
driver and the top-surface gather of a small Johnson-Cook layer per geometry; ``grid`` launches only the grid
kernels (clear_grid, fold, fold_side, grid_update, set_affine_grid) on tiny arrays (quick: the test uses it);
``repro`` is a 12-line pure-Taichi kernel with the same pattern as the old 2D fold (i32 loop bounds, i32 vectors,
then a float64 vector before the loop): on CUDA in float64 its launch should fail (child exit != 0).
Prints one table row per kernel instance and ``RESULT aligned|MISALIGNED``; exit status 1 when misaligned.
On the CPU 3D uses the runtime-loop stencils (unroll off), on CUDA the unrolled ones, as the solver does.
Examples: ``python tools/coating_tmp_align.py``; on a GPU ``python tools/coating_tmp_align.py --device cuda``.
"""

import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GEOMETRIES = ("planar", "axisymmetric", "3d")
PRECISIONS = ("float64", "float32")
ELEM_BYTES = {"f64": 8, "i64": 8, "u64": 8, "f32": 4, "i32": 4, "u32": 4, "f16": 2, "i16": 2, "u16": 2,
              "i8": 1, "u8": 1, "u1": 1}
HEADER = re.compile(r"\[ir_printer[^\]]*\] \[([A-Za-z0-9_]+?)(?:\.[A-Za-z_]+)?\] (.*)$")
TMP = re.compile(r"<\*(\[Tensor \([0-9, ]+\) (\w+)\]|\w+)> \$\d+ = global tmp var \(offset = (\d+) B\)")
MARK = "@@LAUNCH "
SKIP = ("ext_arr_to_ndarray", "ndarray_to_ext_arr", "ndarray_matrix_to_ext_arr", "ext_arr_to_ndarray_matrix",
        "fill_ndarray", "fill_ndarray_matrix")


# ------------------------------------------------------------------ child: compile with print_ir
def _child(scope: str, geometry: str, precision: str, device: str) -> int:
    import numpy as np
    import taichi as ti

    init = ti.init

    def init_ir(*a, **kw):
        kw.update(print_ir=True, log_level="info", offline_cache=False)
        return init(*a, **kw)

    ti.init = init_ir
    fp = ti.f64 if precision == "float64" else ti.f32
    if scope == "repro":
        ti.init(arch=ti.cuda if device == "cuda" else ti.cpu, default_fp=fp)

        @ti.kernel
        def repro_fold(gv: ti.types.ndarray(), ipm: ti.types.ndarray()):
            g = ipm[0]
            sign = ti.Vector([-1.0, 1.0])
            n = ti.Vector([ipm[1], ipm[2]])
            lo = ti.Vector([0, 0])
            hi = n
            hi[0] = 1
            for i, j in ti.ndrange((lo[0], hi[0]), (lo[1], hi[1])):
                gv[g + 1, j] += sign * gv[g - 1, j]

        gv = ti.Vector.ndarray(2, fp, shape=(8, 8))
        ipm = ti.ndarray(ti.i32, shape=3)
        ipm.from_numpy(np.array([3, 8, 8], np.int32))
        print(MARK + "repro_fold", flush=True)
        repro_fold(gv, ipm)
        ti.sync()
        print(MARK + "done", flush=True)
        return 0

    import gpucav.kernels.coating.mpm as K

    def wrap(name):
        fn = getattr(K, name)

        def launch(*args):
            static = tuple(a for a in args if isinstance(a, (bool, int)) and not isinstance(a, float))
            print(f"{MARK}{name}{static}", flush=True)
            return fn(*args)

        setattr(K, name, launch)

    for name in ("clear_grid", "p2g", "fold", "fold_side", "grid_update", "g2p", "jbar_p2g", "stress_update",
                 "gather", "set_affine_grid"):
        wrap(name)
    if scope == "grid":
        ti.init(arch=ti.cuda if device == "cuda" else ti.cpu, default_fp=fp)
        for dim in (2, 3):
            n = (10,) * dim
            gm = ti.ndarray(fp, shape=n)
            gv, gd = ti.Vector.ndarray(dim, fp, shape=n), ti.Vector.ndarray(dim, fp, shape=n)
            gj = ti.Vector.ndarray(2, fp, shape=n)
            prm = ti.ndarray(fp, shape=K.N_FLOAT)
            ipm = ti.ndarray(ti.i32, shape=K.N_INT)
            a = np.zeros(K.N_INT, np.int32)
            a[[K.GOFF, K.NX, K.NY, K.NZ, K.SIDE_NODE, K.SIDE]] = (3, 10, 10, 10 if dim == 3 else 0, 7, K.S_SLIP)
            ipm.from_numpy(a)
            L = ti.ndarray(fp, shape=(dim, dim))
            K.clear_grid(gm, gv, gd, gj, dim)
            for axis in range(dim):
                K.fold(gm, gv, gd, ipm, axis, dim)
            for axis in range(dim - 1):
                K.fold_side(gm, gv, gd, ipm, axis, dim)
            K.grid_update(gm, gv, gd, prm, ipm, 1e-9, dim)
            K.set_affine_grid(gv, prm, ipm, L, dim)
        ti.sync()
        print(MARK + "done", flush=True)
        return 0

    from gpucav.coating.materials import Preset
    from gpucav.coating.options import (Bottom, CoatingConfig, Geometry, LoadConfig, MaterialConfig, MaterialModel,
                                        Side, Spatial, Temporal)
    from gpucav.coating.solver import CoatingMPM
    from gpucav.device import select

    t = 40e-6
    cfg = CoatingConfig(geometry=Geometry(geometry), thickness=t, width=3 * t, cells_across=4, particles_per_cell=2,
                        headroom=0.25, bottom=Bottom.BONDED, side=Side.SLIP, fbar=True,
                        material=MaterialConfig(model=MaterialModel.JOHNSON_COOK, preset=Preset.POLYUREA),
                        load=LoadConfig(amplitude=100e6, radius=t, spatial=Spatial.GAUSSIAN, temporal=Temporal.STEP,
                                        t_peak=20e-9))
    m = CoatingMPM(cfg, select(device), precision=precision)
    dt = 0.5 * m.stable_dt()
    m.substep(dt, m.synthetic_scale(0.0))
    m.drive_affine(np.zeros((m.dim, m.dim)), dt)
    m.top_surface()
    m.ti.sync()
    print(MARK + "done", flush=True)
    return 0


# ------------------------------------------------------------------ parent: parse the IR stream
def scan(lines) -> tuple[list[dict], str]:
    """Kernel instances in compile order: name, launch label, tmps of the 'Offloaded:' and of the last IR."""
    kernels: dict[str, dict] = {}
    order: list[str] = []
    label, cur, block, tail = "", None, None, []
    for line in lines:
        if line.startswith(MARK):
            label = line[len(MARK):].strip()
            continue
        h = HEADER.search(line)
        if h:
            name, stage = h.group(1), h.group(2).strip()
            cur = None
            if not name.startswith(SKIP):
                k = kernels.get(name)
                if k is None:
                    k = kernels[name] = {"kernel": name, "launch": label, "offloaded": [], "last": []}
                    order.append(name)
                k["last"] = []
                block = k["last"]
                if stage.startswith("Offloaded"):
                    k["offloaded"] = []
                    cur = (k["offloaded"], block)
                else:
                    cur = (block,)
            continue
        if cur is not None and "global tmp var" in line:
            m = TMP.search(line)
            if m:
                typ, elem, off = m.group(1), m.group(2) or m.group(1), int(m.group(3))
                for b in cur:
                    if (typ, elem, off) not in b:
                        b.append((typ, elem, off))
        else:
            tail.append(line)
            tail = tail[-40:]
    return [kernels[n] for n in order], "".join(tail)


def misaligned(tmps) -> list[str]:
    return [f"{t}@{o}" for t, e, o in tmps if o % ELEM_BYTES.get(e, 1)]


def _fmt(tmps) -> str:
    return ", ".join(f"{t}@{o}" for t, _, o in sorted(tmps, key=lambda x: x[2])) or "-"


def check(scope: str, geometry: str, precision: str, device: str) -> tuple[list[dict], int, str]:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", "--scope", scope, "--geometry", geometry,
           "--precision", precision, "--device", device]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors="replace",
                         env=env, cwd=str(ROOT))
    ks, tail = scan(p.stdout)
    rc = p.wait()
    return ks, rc, tail


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scope", choices=("solver", "grid", "repro"), default="solver")
    ap.add_argument("--geometry", choices=GEOMETRIES + ("all",), default="all")
    ap.add_argument("--precision", choices=PRECISIONS + ("all",), default="all")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        return _child(a.scope, a.geometry, a.precision, a.device)
    geos = GEOMETRIES if a.geometry == "all" else (a.geometry,)
    if a.scope != "solver":
        geos = ("all",)
    precs = PRECISIONS if a.precision == "all" else (a.precision,)
    bad_total, failed = 0, []
    for prec in precs:
        for geo in geos:
            ks, rc, tail = check(a.scope, geo, prec, a.device)
            print(f"== {a.scope} {geo} {prec} on {a.device}: {len(ks)} kernels, child exit {rc}")
            for k in ks:
                bad = misaligned(k["last"])
                bad_total += len(bad)
                print(f"  {k['kernel']:24s} {k['launch']:34s} offloaded: {_fmt(k['offloaded'])}")
                print(f"  {'':24s} {'':34s} final:     {_fmt(k['last'])}"
                      + (f"   <<< MISALIGNED {', '.join(bad)}" if bad else ""))
            if rc != 0:
                failed.append(f"{a.scope} {geo} {prec}")
                print("  child failed; its last output:\n" + tail)
    verdict = "MISALIGNED" if bad_total else "aligned"
    print(f"RESULT {verdict}: {bad_total} misaligned temporaries"
          + (f"; child failed: {', '.join(failed)}" if failed else ""))
    return 1 if bad_total or failed else 0


if __name__ == "__main__":
    sys.exit(main())
