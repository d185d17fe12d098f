"""VTK output through pyvista (imported lazily) with one .pvd collection per stream."""
from __future__ import annotations

import os
import re
from pathlib import Path
from xml.sax.saxutils import quoteattr

from .atomic import atomic_path, write_text

_EXT = {"ImageData": ".vti", "UniformGrid": ".vti", "RectilinearGrid": ".vtr", "PolyData": ".vtp",
        "UnstructuredGrid": ".vtu", "StructuredGrid": ".vts"}


def extension_for(dataset) -> str:
    for cls in type(dataset).__mro__:
        if cls.__name__ in _EXT:
            return _EXT[cls.__name__]
    raise TypeError(f"vtk: no file type for {type(dataset).__name__}")


def write_dataset(path: str | os.PathLike, dataset) -> Path:
    """Save a pyvista dataset atomically (binary XML)."""
    with atomic_path(path) as tmp:
        dataset.save(str(tmp), binary=True)
    return Path(path)


class PvdWriter:
    """Keeps the frames of each stream and rewrites ``<stream>.pvd`` after each frame."""

    def __init__(self, out_dir: str | os.PathLike):
        self.out_dir = Path(out_dir)
        self.frames: dict[str, list[tuple[float, str]]] = {}

    def add(self, stream: str, frame: int, t: float, dataset) -> Path:
        rel = f"vtk/{stream}_{frame:05d}{extension_for(dataset)}"
        path = write_dataset(self.out_dir / rel, dataset)
        entries = [e for e in self.frames.setdefault(stream, []) if e[1] != rel] + [(t, rel)]
        self.frames[stream] = entries
        body = "\n".join(f'    <DataSet timestep="{ti:.9e}" group="" part="0" file={quoteattr(f)}/>'
                         for ti, f in entries)
        write_text(self.out_dir / f"{stream}.pvd",
                   '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
                   f"{body}\n  </Collection>\n</VTKFile>\n")
        return path

    def scan_existing(self) -> None:
        """On restart, pick up the frames already listed in the .pvd files."""
        for pvd in self.out_dir.glob("*.pvd"):
            rows = re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd.read_text())
            self.frames[pvd.stem] = [(float(t), f) for t, f in rows]
