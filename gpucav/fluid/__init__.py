"""Compressible multi-material finite-volume solver (Warp).

options.py: the ``Case.fluid`` section and ``check_case``; solver.py: FluidSolver (arrays and
options, no Case); adapter.py: the loop's Module (``make_module(case, device)``); device kernels:
``gpucav.kernels.fluid``.  This file imports options.py only (``gpucav.config`` runs it).
"""
from __future__ import annotations

from .options import (AxisConfig, Boundary, BoundaryConfig, Clock, Ellipsoid, FluidConfig, Geometry, InitialConfig, Layer,
                      Limiter, MaterialConfig, ProbeConfig, Profile, RegionState, Report, Riemann, TimeScheme,
                      WallPressure, check_case, wall_side)


__all__ = ["AxisConfig", "Boundary", "BoundaryConfig", "Clock", "Ellipsoid", "FluidConfig", "Geometry", "InitialConfig",
           "Layer", "Limiter", "MaterialConfig", "ProbeConfig", "Profile", "RegionState", "Report", "Riemann",
           "TimeScheme", "WallPressure", "check_case", "wall_side"]
