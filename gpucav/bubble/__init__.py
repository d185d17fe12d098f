"""Spherical bubble dynamics: Rayleigh-Plesset, Keller-Herring (paper eq. 15), Gilmore.

``options.py`` is the Case section, ``ode.py`` the equations and the adaptive
solver (no Case), ``adapter.py`` the coupling loop's module.
"""
from __future__ import annotations

from .ode import (RAYLEIGH_FACTOR, BubbleParams, SphericalBubble, gilmore_accel, keller_herring_accel,
                  minnaert_frequency, rayleigh_time, rp_accel, rp_energy)
from .options import BubbleModel, SphericalBubbleConfig

__all__ = ["RAYLEIGH_FACTOR", "BubbleParams", "SphericalBubble", "gilmore_accel", "keller_herring_accel",
           "minnaert_frequency", "rayleigh_time", "rp_accel", "rp_energy", "BubbleModel", "SphericalBubbleConfig"]

