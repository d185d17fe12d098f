"""Euler-Lagrange tracked nuclei (paper sections 2.2.1-2.2.2, eq. 15-17).

``options.py`` is the Case section, ``solver.py`` the device state and operations (no Case),
``adapter.py`` the coupling loop's module, ``bench.py`` the benchmark; kernels in
``gpucav.kernels.nuclei``.
"""
from __future__ import annotations

from .options import BubbleSoundSpeed, ConversionConfig, InflowInjection, NucleiConfig, NucleiReport, Nucleus, ReferenceField, SeedRegion, SizeConfig, SizeDistribution, StepLimit, check_case

__all__ = ["BubbleSoundSpeed", "ConversionConfig", "NucleiConfig", "NucleiReport", "Nucleus", "ReferenceField", "SeedRegion", "InflowInjection", "SizeConfig", "SizeDistribution", "StepLimit", "check_case"]
