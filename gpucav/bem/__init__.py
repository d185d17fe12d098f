"""Boundary-element bubble near a rigid wall (paper sections 2.1, 3.1).

* ``options.py``: the Case section (BemConfig, BemGeometry, ShearFlowConfig) and ``check_case``;
* solvers: ``axisym.py`` (meridian curve, ring kernels; with meridian.py, ring.py, jet.py) and
  ``panel3d.py`` (triangular panels, Warp kernels in gpucav.kernels.bem; with mesh3d.py, shear.py);
* adapters: ``module.py`` (axisymmetric) and ``module3d.py`` (3D) are the loop's modules,
  ``adapter.make_module(case, device)`` picks one by ``case.bem.geometry``;
* ``physics.py`` (the bubble's constants from a Case), ``handoff_fields.py`` (the hand-off state
  for the compressible solver, gpucav.contracts.HandoffState), ``output.py`` (VTK, plots).
"""
from __future__ import annotations

from .options import BemConfig, BemGeometry, ShearFlowConfig, check_case


__all__ = ["BemConfig", "BemGeometry", "ShearFlowConfig", "check_case"]
