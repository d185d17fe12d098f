"""Registers, stack frame, instructions and global loads per kernel of the viscous kernels' CUDA build, on a
machine without a GPU: Warp's bundled NVRTC compiles each module for ``--arch`` (default 90, H100/H200) into a
cubin, whose ELF attributes this script reads (no CUDA tools needed).

    python tools/visc_cubin_report.py [--arch 90] [--real float32] [--nmat 1] [--dim 3] [--max-registers 64 ...]
                                      [--stage] [--keep DIR]

Rows: the solver's kernels (kernels/fluid/viscous.py), the frozen c479577 kernels (tools/visc_stored_kernel.py),
the b1e3326 kernel (tools/visc_legacy_kernel.py), each ``--max-registers`` variant of the solver's divergence
kernel, and with ``--stage`` the time-step module (compute_face_flux etc., for comparison; ~20 s to build).
``regs``: registers a thread (EIATTR_REGCOUNT); ``frame``: stack bytes a thread (local memory: spills and
run-time-indexed arrays; EIATTR_FRAME_SIZE); ``instr``: static SASS instructions (unrolled, so about the
instructions a thread executes, slow paths included); ``LDG``: static global loads (opcode 0x981 of sm_70+).
"""
from __future__ import annotations

import argparse
import struct
import sys
import tempfile
from pathlib import Path
from types import SimpleNamespace

sys.path.insert(0, str(Path(__file__).resolve().parent))

EIATTR = {0x2F: "regs", 0x11: "frame"}


def _sections(b: bytes) -> list[dict]:
    shoff = struct.unpack_from("<Q", b, 0x28)[0]
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", b, 0x3A)
    secs = []
    for i in range(shnum):
        name, typ, _flags, _addr, off, size, link, info, _align, _ent = struct.unpack_from("<IIQQQQIIQQ", b,
                                                                                           shoff + i * shentsize)
        secs.append(dict(name=name, type=typ, off=off, size=size, link=link, info=info))
    strtab = secs[shstrndx]
    for s in secs:
        start = strtab["off"] + s["name"]
        s["sname"] = b[start:b.index(b"\0", start)].decode()
    return secs


def cubin_kernels(path: Path) -> dict[str, dict]:
    """{kernel name: {'regs', 'frame', 'instr', 'LDG'}} of a CUDA cubin (sm_70 or newer)."""
    b = path.read_bytes()
    secs = _sections(b)
    symtab = next(s for s in secs if s["type"] == 2)
    strs = secs[symtab["link"]]
    syms = []
    for n in range(symtab["size"] // 24):
        nm = struct.unpack_from("<I", b, symtab["off"] + 24 * n)[0]
        start = strs["off"] + nm
        syms.append(b[start:b.index(b"\0", start)].decode())
    attrs: dict[str, dict] = {}
    for s in secs:
        if s["sname"] != ".nv.info":
            continue
        p, end = s["off"], s["off"] + s["size"]
        while p < end:
            fmt, attr = b[p], b[p + 1]
            if fmt == 4:  # EIFMT_SVAL: u16 size, then (symbol index, value) for the per-function attributes
                size = struct.unpack_from("<H", b, p + 2)[0]
                if attr in EIATTR and size == 8:
                    sym, value = struct.unpack_from("<II", b, p + 4)
                    attrs.setdefault(syms[sym], {})[EIATTR[attr]] = value
                p += 4 + size
            elif fmt == 3:  # EIFMT_HVAL
                p += 4
            else:
                p += 2
    out = {}
    for s in secs:
        if not s["sname"].startswith(".text."):
            continue
        code = b[s["off"]:s["off"] + s["size"]]
        ops = [struct.unpack_from("<Q", code, 16 * q)[0] & 0xFFF for q in range(len(code) // 16)]
        row = dict(attrs.get(syms[s["info"]], {}))
        row.update(instr=len(ops), LDG=sum(op == 0x981 for op in ops))
        name = s["sname"][len(".text."):].replace("build__locals__", "").split("_cuda_kernel")[0]
        out[name.rsplit("_", 1)[0]] = row
    return out


def compile_module(module_name: str, arch: int, out: Path) -> dict[str, dict]:
    import warp as wp

    paths = wp.compile_aot_module(wp.get_module(module_name), arch=arch, module_dir=str(out), use_ptx=False)
    return cubin_kernels(Path(paths[0]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arch", type=int, default=90)
    ap.add_argument("--real", default="float32", choices=("float32", "float64"))
    ap.add_argument("--nmat", type=int, default=1)
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--max-registers", type=int, action="append", default=[])
    ap.add_argument("--stage", action="store_true", help="also the time-step module (compute_face_flux, ...)")
    ap.add_argument("--keep", help="write the .cu / .cubin files here (default: a temporary folder)")
    a = ap.parse_args(argv)

    import warp as wp

    wp.config.quiet = True
    wp.init()
    import visc_legacy_kernel
    import visc_stored_kernel
    from gpucav.kernels.fluid import kernels_for, stage_kernels_for, viscous

    real = getattr(wp, a.real)
    tag = f"{a.real}_n{a.nmat}_d{a.dim}"
    mods = []
    for label, build, kw in [("solver (viscous.py)", viscous, {}), ("c479577 stored", visc_stored_kernel, {}),
                             ("b1e3326 legacy", visc_legacy_kernel, {})] + \
            [(f"solver, max {r} registers", viscous, {"max_registers": r}) for r in a.max_registers]:
        ns = SimpleNamespace(real=real, N=a.nmat, D=a.dim, vec3r=kernels_for(real).vec3r,
                             module=f"gpucav_visc_report_{len(mods)}_{tag}")
        build.build(real, ns, **kw)
        mods.append((label, ns.module))
    if a.stage:
        mods.append(("time step (stage module)", stage_kernels_for(real, a.nmat, a.dim).module))
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(a.keep) if a.keep else Path(tmp)
        print(f"sm_{a.arch}, {tag}: regs / frame bytes / static SASS instructions / global loads per kernel")
        for label, name in mods:
            print(f"{label}:")
            for kernel, row in sorted(compile_module(name, a.arch, root / name).items()):
                print(f"  {kernel:28s} regs {row.get('regs', -1):4d}  frame {row.get('frame', -1):4d}  "
                      f"instr {row['instr']:6d}  LDG {row['LDG']:4d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
