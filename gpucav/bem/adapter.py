"""The BEM's entry for the coupling loop: ``make_module(case, device)``.

The axisymmetric boundary-element bubble (:class:`gpucav.bem.module.BemModule`) by default,
the 3D triangular-panel bubble (:class:`gpucav.bem.module3d.Bem3DModule`) when
``case.bem.geometry`` is '3d'.  Validation (gpucav.bem.options) has already rejected what
cannot run.
"""
from __future__ import annotations

from .module import BemModule
from .module3d import Bem3DModule
from .options import BemGeometry


def make_module(case, device=None):
    """The BEM module for ``case``."""
    if case.bem.geometry == BemGeometry.THREE_D:
        return Bem3DModule(case, device)
    return BemModule(case, device)


__all__ = ["make_module", "BemModule", "Bem3DModule"]
