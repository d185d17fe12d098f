"""Coating module: explicit MPM layer (Taichi) that pits, deforms and fails under wall pressure.

Files: ``options.py`` (the Case section and ``check_case``), ``materials.py``
(presets, their sources, resolution), ``solver.py`` (the driver, one code for
plane strain, r-z and 3D, on arrays and options sections), ``table_load.py`` (tabulated
p(r, t)), ``adapter.py`` (the loop's Module, ``make_module(case, device)``),
``plots.py``, ``bench.py``; the Taichi kernels are in ``gpucav.kernels.coating``.

This file re-exports the options names only: it runs whenever gpucav.config
imports ``coating.options``, so it must not import Taichi, the solver or the
adapter.
"""
from __future__ import annotations

from .options import (Bottom, CoatingConfig, Coupling, Geometry, LoadConfig, LoadSource, MaterialConfig,
                      MaterialModel, Preset, Side, Spatial, Temporal, check_case)

__all__ = ["check_case", "CoatingConfig", "MaterialConfig", "LoadConfig", "Geometry", "MaterialModel", "Preset",
           "Bottom", "Side", "LoadSource", "Spatial", "Temporal", "Coupling"]
