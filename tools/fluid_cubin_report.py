"""Registers, stack frame, instructions, global loads and stores per kernel of the fluid solver's CUDA build
(the "split" stage path: compute_face_flux (one kernel per axis since flux-flat: compute_face_flux_x/_y/_z),
update_stage, compute_primitives, max_signal_rate, find_bad_cell, and the viscous module's max_viscous_rate),
with ``--stored`` also the b61c743 max_signal_rate / max_viscous_rate / update_stage of
tools/step_stored_kernels.py (rows "... (b61c743)", module "stored"),
on a machine without a GPU.  Warp's bundled NVRTC compiles the modules for ``--arch`` (default 90, H100/H200)
into cubins; the ELF attributes and the SASS opcodes are read by tools/visc_cubin_report.py's parser.

    python tools/fluid_cubin_report.py [--arch 90] [--real float32 ...] [--nmat 1 ...] [--dim 3]
                                       [--all] [--markdown] [--keep DIR]

``--real`` / ``--nmat`` may be repeated (default: float32 and float64, 1 and 2 materials).  ``--all``: every
kernel of the stage module and of the common module, not only the split path's five.  Columns: ``regs``
(EIATTR_REGCOUNT), ``frame`` (stack bytes a thread: spills and run-time-indexed local arrays,
EIATTR_FRAME_SIZE), ``instr`` (static SASS instructions; unrolled code, so roughly what a thread executes,
slow paths included), ``LDG`` / ``STG`` (static global loads 0x981 / stores 0x986 of sm_70+).
The common module (kernels_for: max_signal_rate, find_bad_cell) has the material count and the dimension as
run-time arguments, so it is one build per float type.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

SPLIT = ("compute_face_flux", "compute_face_flux_x", "compute_face_flux_y", "compute_face_flux_z",  # before / after
         "update_stage", "compute_primitives", "max_signal_rate", "find_bad_cell", "max_viscous_rate")


def compile_module(module_name: str, arch: int, out: Path) -> dict[str, dict]:
    """visc_cubin_report.cubin_kernels' rows of one module's cubin, plus ``STG`` (global stores)."""
    import struct

    import warp as wp
    from visc_cubin_report import _sections, cubin_kernels

    path = Path(wp.compile_aot_module(wp.get_module(module_name), arch=arch, module_dir=str(out),
                                      use_ptx=False)[0])
    rows = cubin_kernels(path)
    b = path.read_bytes()
    for s in _sections(b):
        if not s["sname"].startswith(".text."):
            continue
        code = b[s["off"]:s["off"] + s["size"]]
        ops = [struct.unpack_from("<Q", code, 16 * q)[0] & 0xFFF for q in range(len(code) // 16)]
        name = s["sname"][len(".text."):].replace("build__locals__", "").split("_cuda_kernel")[0]
        rows[name.rsplit("_", 1)[0]]["STG"] = sum(op == 0x986 for op in ops)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arch", type=int, default=90)
    ap.add_argument("--real", action="append", choices=("float32", "float64"))
    ap.add_argument("--nmat", type=int, action="append")
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--all", action="store_true", help="every kernel of the two modules")
    ap.add_argument("--markdown", action="store_true", help="print a markdown table")
    ap.add_argument("--stored", action="store_true", help="also the frozen b61c743 time-step limit kernels")
    ap.add_argument("--keep", help="write the .cu / .cubin files here (default: a temporary folder)")
    a = ap.parse_args(argv)
    reals = a.real or ["float32", "float64"]
    nmats = a.nmat or [1, 2]

    import warp as wp

    wp.config.quiet = True
    wp.init()

    from types import SimpleNamespace

    import step_stored_kernels
    from gpucav.kernels.fluid import kernels_for, stage_kernels_for, viscous_kernels_for

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(a.keep) if a.keep else Path(tmp)
        for rname in reals:
            real = getattr(wp, rname)
            common = compile_module(kernels_for(real).module, a.arch, root / f"common_{rname}")
            for nmat in nmats:
                mod = stage_kernels_for(real, nmat, a.dim).module
                stage = compile_module(mod, a.arch, root / mod)
                vmod = viscous_kernels_for(real, nmat, a.dim).module
                visc = compile_module(vmod, a.arch, root / vmod)
                merged = {**{k: ("common", v) for k, v in common.items()},
                          **{k: ("stage", v) for k, v in stage.items()},
                          "max_viscous_rate": ("visc", visc["max_viscous_rate"])}
                if a.stored:
                    ns = SimpleNamespace(cell_rho_c=kernels_for(real).cell_rho_c, N=nmat, D=a.dim,
                                         module=f"gpucav_cubin_stored_{rname}_n{nmat}_d{a.dim}")
                    step_stored_kernels.build_signal(real, ns)
                    step_stored_kernels.build_viscous(real, ns)
                    nu = SimpleNamespace(**vars(stage_kernels_for(real, nmat, a.dim)))
                    nu.module = ns.module + "_update"
                    step_stored_kernels.build_update(real, nu)
                    for m in (ns.module, nu.module):
                        for k, v in compile_module(m, a.arch, root / m).items():
                            merged[f"{k.split('__locals__')[-1]} (b61c743)"] = ("stored", v)
                names = sorted(merged) if a.all else [k for k in SPLIT if k in merged]
                if not a.all:
                    names += sorted(k for k in merged if k.endswith("(b61c743)"))
                for k in names:
                    rows.append((rname, nmat, k, merged[k][0], merged[k][1]))
    if a.markdown:
        print(f"| sm_{a.arch}, {a.dim}D | real | N | module | regs | frame B | SASS instr | LDG | STG |")
        print("|---|---|---|---|---|---|---|---|---|")
        for rname, nmat, k, m, r in rows:
            print(f"| {k} | {rname} | {nmat} | {m} | {r.get('regs', -1)} | {r.get('frame', -1)} | "
                  f"{r['instr']} | {r['LDG']} | {r['STG']} |")
    else:
        print(f"sm_{a.arch}, {a.dim}D: regs / frame bytes / static SASS instructions / global loads / stores")
        for rname, nmat, k, m, r in rows:
            print(f"  {rname} N={nmat} {k:34s} ({m:6s}) regs {r.get('regs', -1):4d}  frame {r.get('frame', -1):4d}"
                  f"  instr {r['instr']:6d}  LDG {r['LDG']:4d}  STG {r['STG']:4d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
