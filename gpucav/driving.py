"""The driving (far-field) pressure p_inf(t): its Case section and its evaluation.

Used by the spherical bubble, the BEM bubble, the fluid's far-field boundary
and the nuclei.  ``driving_pressure(drv, t)`` gives p_inf [Pa] at scalar or
array t [s], ``driving_pressure_rate(drv, t)`` its time derivative [Pa/s]
(the Keller-Miksis term); ``driving_breakpoints(drv)`` the times where p_inf or its slope
jumps, where ODE integrators restart.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np


class DriveKind(str, enum.Enum):
    """Shape of the far-field (driving) pressure p_inf(t)."""

    CONSTANT = "constant"  # p_inf = p0
    STEP = "step"  # p0 for t < t0, p1 after
    RAMP = "ramp"  # p0 until t0, linear to p1 at t1, p1 after
    SINE = "sine"  # p0 + amplitude * sin(2 pi f (t - t0)) for t >= t0
    PULSE = "pulse"  # p0, then p1 on [t0, t1), then p0 again (e.g. fig. 31)
    TABLE = "table"  # linear interpolation in (table_t, table_p), constant outside
    SINE_SQUARED = "sine_squared"  # p0 + amplitude * sin^2(pi (t - t0) / (t1 - t0)) on [t0, t1], p0 outside


@dataclass(frozen=True)
class DrivingPressure:
    """Far-field pressure p_inf(t) [Pa] seen by bubbles (and the fluid's far field)."""

    kind: DriveKind = DriveKind.CONSTANT
    p0: float = 101325.0  # initial / base pressure [Pa]
    p1: float = 101325.0  # pressure after the step or ramp [Pa]
    t0: float = 0.0  # start of the change [s]
    t1: float = 0.0  # end of ramp / pulse [s]
    amplitude: float = 0.0  # sine amplitude [Pa]
    frequency: float = 0.0  # sine frequency [Hz]
    table_t: tuple[float, ...] = ()  # tabulated times [s], increasing
    table_p: tuple[float, ...] = ()  # tabulated pressures [Pa]

    def problems(self) -> list[str]:
        p: list[str] = []
        if self.kind in (DriveKind.RAMP, DriveKind.PULSE, DriveKind.SINE_SQUARED) and not self.t1 > self.t0:
            p.append(f"t1: must be > t0 for kind '{self.kind.value}', got t0={self.t0}, t1={self.t1}")
        if self.kind == DriveKind.SINE and self.frequency <= 0:
            p.append(f"frequency: must be > 0 Hz for kind 'sine', got {self.frequency}")
        if self.kind == DriveKind.TABLE:
            if len(self.table_t) < 2 or len(self.table_t) != len(self.table_p):
                p.append("table_t/table_p: need two or more (t, p) pairs of equal length")
            elif any(b <= a for a, b in zip(self.table_t, self.table_t[1:])):
                p.append("table_t: times must increase strictly")
        return p


def driving_pressure(drv: DrivingPressure, t):
    """p_inf(t) [Pa] for scalar or array t [s]."""
    t = np.asarray(t, dtype=float)
    k = drv.kind
    if k == DriveKind.CONSTANT:
        p = np.full_like(t, drv.p0)
    elif k == DriveKind.STEP:
        p = np.where(t < drv.t0, drv.p0, drv.p1)
    elif k == DriveKind.RAMP:
        s = np.clip((t - drv.t0) / (drv.t1 - drv.t0), 0.0, 1.0)
        p = drv.p0 + (drv.p1 - drv.p0) * s
    elif k == DriveKind.PULSE:
        p = np.where((t >= drv.t0) & (t < drv.t1), drv.p1, drv.p0)
    elif k == DriveKind.SINE:
        p = np.where(t < drv.t0, drv.p0, drv.p0 + drv.amplitude * np.sin(2 * np.pi * drv.frequency * (t - drv.t0)))
    elif k == DriveKind.TABLE:
        p = np.interp(t, drv.table_t, drv.table_p)
    elif k == DriveKind.SINE_SQUARED:
        inside = (t >= drv.t0) & (t <= drv.t1)
        p = np.where(inside, drv.p0 + drv.amplitude * np.sin(np.pi * (t - drv.t0) / (drv.t1 - drv.t0)) ** 2, drv.p0)
    else:  # pragma: no cover - enum is closed
        raise ValueError(f"driving.kind: unsupported {k!r}")
    return float(p) if p.ndim == 0 else p


def driving_pressure_rate(drv: DrivingPressure, t):
    """dp_inf/dt [Pa/s] for scalar or array t [s], analytic per kind.

    Zero for constant, step and pulse drives (their jumps are breakpoints where the
    integrators restart, so a delta never enters); one-sided (the rate of the piece
    starting at t) at ramp and table kinks.
    """
    t = np.asarray(t, dtype=float)
    k = drv.kind
    if k in (DriveKind.CONSTANT, DriveKind.STEP, DriveKind.PULSE):
        r = np.zeros_like(t)
    elif k == DriveKind.RAMP:
        r = np.where((t >= drv.t0) & (t < drv.t1), (drv.p1 - drv.p0) / (drv.t1 - drv.t0), 0.0)
    elif k == DriveKind.SINE:
        w = 2 * np.pi * drv.frequency
        r = np.where(t < drv.t0, 0.0, drv.amplitude * w * np.cos(w * (t - drv.t0)))
    elif k == DriveKind.TABLE:
        tt, pp = np.asarray(drv.table_t, dtype=float), np.asarray(drv.table_p, dtype=float)
        slopes = np.diff(pp) / np.diff(tt)
        idx = np.searchsorted(tt, t, side="right") - 1
        r = np.where((idx >= 0) & (idx < len(slopes)), slopes[np.clip(idx, 0, len(slopes) - 1)], 0.0)
    elif k == DriveKind.SINE_SQUARED:
        tau = drv.t1 - drv.t0
        inside = (t >= drv.t0) & (t <= drv.t1)
        r = np.where(inside, drv.amplitude * np.pi / tau * np.sin(2 * np.pi * (t - drv.t0) / tau), 0.0)
    else:  # pragma: no cover - enum is closed
        raise ValueError(f"driving.kind: unsupported {k!r}")
    return float(r) if r.ndim == 0 else r


def driving_breakpoints(drv: DrivingPressure) -> list[float]:
    """Times where p_inf(t) or its slope jumps: the integrator restarts there."""
    if drv.kind in (DriveKind.STEP, DriveKind.SINE):
        return [drv.t0]
    if drv.kind in (DriveKind.RAMP, DriveKind.PULSE, DriveKind.SINE_SQUARED):
        return [drv.t0, drv.t1]
    if drv.kind == DriveKind.TABLE:
        return list(drv.table_t)
    return []


__all__ = ["DriveKind", "DrivingPressure", "driving_pressure", "driving_pressure_rate", "driving_breakpoints"]
