"""Registers, stack frame, local / global loads and stores, instructions and double-precision divisions per
kernel of the 3D nuclei kernels' CUDA build (kernels/nuclei: one module per fluid float type, the nuclei state
float64), on a machine without a GPU.  Warp's bundled NVRTC compiles the module for ``--arch`` (default 90,
H100/H200) into a cubin; the ELF attributes are read by tools/visc_cubin_report.py's parser and the SASS opcodes
counted here (sm_70+ encoding, the low 12 bits of each 128-bit instruction).

    python tools/nuclei_cubin_report.py [--arch 90] [--real float32 ...] [--all] [--stored] [--markdown]
                                        [--keep DIR]

Default: the float32 fluid (the bench's ``gpucav bench nuclei --device cuda --arg n=256``), the kernels of the
bench's coupled step (``HOT``); ``--all`` every kernel of the module; ``--stored`` also the frozen pre-rewrite
kernels of tools/nuclei_stored_kernel.py (module of their own).  Columns: ``regs`` (EIATTR_REGCOUNT), ``frame``
(stack bytes a thread: spills and run-time-indexed local arrays, EIATTR_FRAME_SIZE), ``LDL`` / ``STL`` (static
local loads 0x983 / stores 0x387), ``LDG`` / ``STG`` (global loads 0x981 / stores 0x986), ``instr`` (static SASS
instructions, slow paths included), ``MUFU`` (0x308: the reciprocal / rsqrt seeds, one per f64 division or
square root on the fast path) and ``CALL`` (0x944 relative calls: the division / sqrt slow paths NVRTC emits
as subroutines).  Static counts: a loop body counts once.
"""
from __future__ import annotations

import argparse
import collections
import struct
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

#: the kernels of the bench's coupled step (NucleiSolver: sample, radial step, deposit), and step_nuclei_sorted
#: (tools/nuclei_kernel_bench.py's variant)
HOT = ("prepare_nuclei", "sample_differences", "sample_fluid_sorted", "correct_pressure", "step_nuclei",
       "step_nuclei_sorted", "bubble_sources", "volume_acceleration", "deposit_rows", "deposit_gather_near",
       "add_mixture_sources")
#: SASS opcodes counted (sm_70+: low 12 bits)
OPS = {"LDL": 0x983, "STL": 0x387, "LDG": 0x981, "STG": 0x986, "MUFU": 0x308, "CALL": 0x944}


def kernel_opcodes(path: Path) -> dict[str, collections.Counter]:
    """{kernel name: Counter of SASS opcodes} of a cubin's .text sections (names as cubin_kernels gives them)."""
    from visc_cubin_report import _sections

    b = path.read_bytes()
    out = {}
    for s in _sections(b):
        if not s["sname"].startswith(".text."):
            continue
        code = b[s["off"]:s["off"] + s["size"]]
        ops = collections.Counter(struct.unpack_from("<Q", code, 16 * q)[0] & 0xFFF for q in range(len(code) // 16))
        name = s["sname"][len(".text."):].replace("build__locals__", "").split("_cuda_kernel")[0]
        out[name.rsplit("_", 1)[0]] = ops
    return out


def module_rows(module_name: str, arch: int, out: Path) -> dict[str, dict]:
    """visc_cubin_report.cubin_kernels' rows (regs, frame, instr) of one module plus the OPS counts."""
    import warp as wp
    from visc_cubin_report import cubin_kernels

    path = Path(wp.compile_aot_module(wp.get_module(module_name), arch=arch, module_dir=str(out),
                                      use_ptx=False)[0])
    rows = {_short(k): v for k, v in cubin_kernels(path).items()}
    for name, ops in kernel_opcodes(path).items():
        rows[_short(name)].update({k: ops[v] for k, v in OPS.items()})
    return rows


def _short(name: str) -> str:
    """The kernel's own name (the frozen copies' build functions leave '_projection__locals__' before it)."""
    return name.split("__locals__")[-1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arch", type=int, default=90)
    ap.add_argument("--real", action="append", choices=("float32", "float64"))
    ap.add_argument("--all", action="store_true", help="every kernel of the module")
    ap.add_argument("--stored", action="store_true", help="also tools/nuclei_stored_kernel.py's frozen kernels")
    ap.add_argument("--markdown", action="store_true", help="print a markdown table")
    ap.add_argument("--keep", help="write the .cu / .cubin files here (default: a temporary folder)")
    a = ap.parse_args(argv)

    import warp as wp

    wp.config.quiet = True
    wp.init()
    from gpucav.kernels.nuclei import kernels_for

    table = []
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(a.keep) if a.keep else Path(tmp)
        for rname in a.real or ["float32"]:
            real = getattr(wp, rname)
            mods = [("solver", kernels_for(real).module)]
            if a.stored:
                import nuclei_stored_kernel

                mods.append(("stored", nuclei_stored_kernel.kernels_for(real).module))
            for label, mod in mods:
                rows = module_rows(mod, a.arch, root / mod)
                names = sorted(rows) if a.all else [k for k in HOT if k in rows]
                table += [(rname, label, k, rows[k]) for k in names]
    cols = ("regs", "frame", "LDL", "STL", "LDG", "STG", "instr", "MUFU", "CALL")
    if a.markdown:
        print(f"| sm_{a.arch} kernel | fluid | version | " + " | ".join(cols) + " |")
        print("|---|---|---|" + "---|" * len(cols))
        for rname, label, k, r in table:
            print(f"| {k} | {rname} | {label} | " + " | ".join(str(r.get(c, -1)) for c in cols) + " |")
    else:
        print(f"sm_{a.arch}: " + " / ".join(cols) + " per kernel (nuclei state float64)")
        for rname, label, k, r in table:
            print(f"  {rname} {label:6s} {k:24s} " + "  ".join(f"{c} {r.get(c, -1):5d}" for c in cols))
    return 0


if __name__ == "__main__":
    sys.exit(main())
