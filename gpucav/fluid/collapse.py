"""The two wall-pressure peaks of a bubble collapsing next to a wall (report 'wall_collapse', paper Fig. 7).

A bubble that collapses near a wall with a re-entrant jet loads the wall twice: first when the
jet, having crossed the bubble, hits the liquid film and the wall (water hammer, then the jet's
stagnation flow), then when the toroidal bubble left after the jet's break-through collapses
(the paper: "the correspondence between the bubble minimum volume and the second distinct
pressure peak").  From the largest wall pressure of every fluid step, P(t) = max_wall p, and the
gas volume V(t) recorded every few steps:

* ring window: the contiguous run of samples around the minimum of V where V <= (1 + f) V_min
  (f = ``RING_VOLUME_FRACTION``), widened by one sample spacing on each side (the volume is only
  known at its records); none while that run reaches the last sample (no rebound seen yet);
* ring peak: the largest P in the ring window (``peak_wall_pressure_ring``, ``t_peak_ring``, and
  where on the wall, ``r_peak_ring``);
* jet peak: the first local maximum of P before the ring window that reaches half of the largest
  P before it (``peak_wall_pressure_jet``, ``t_peak_jet``, ``r_peak_jet``); "local" over +-w, with
  w = ``JET_WINDOW_FRACTION`` of the time from the first record to the ring window, so the jet's
  own impact hump is found and not the later humps of its stagnation flow.

Both peaks are NaN when their window holds no record (e.g. a run that ends before the bubble's
minimum volume).

The summary's collapse keys (FluidModule.summary) share the helpers below: the gas volume's growth peak,
the collapse minimum after it (a fall of COLLAPSE_DROP_FRACTION of the volume range), whether a volume
varies beyond round-off, and the wall-centre items from the volume's peak on.
"""
from __future__ import annotations

import math

import numpy as np

# ring window: gas volume within 25 % of its minimum (R_eq within 7.7 %); on the fig07 BEM start (64^2) the
# minimum-volume plateau has two dips 12 % apart in volume, 0.3 us apart, and the window spans both [-]
RING_VOLUME_FRACTION = 0.25
JET_WINDOW_FRACTION = 0.05  # jet peak: local maximum over +- 5 % of the time before the ring window [-]


def ring_window(t_samples, volume_samples, fraction: float = RING_VOLUME_FRACTION) -> tuple[float, float]:
    """(t_lo, t_hi) of the samples around the volume minimum with V <= (1 + fraction) V_min, one spacing wider."""
    t = np.asarray(t_samples, float)
    v = np.asarray(volume_samples, float)
    ok = np.isfinite(v) & np.isfinite(t)
    t, v = t[ok], v[ok]
    if v.size < 2:
        return math.nan, math.nan
    k = int(np.argmin(v))
    low = v <= (1.0 + fraction) * v[k]
    a = k
    while a > 0 and low[a - 1]:
        a -= 1
    b = k
    while b < v.size - 1 and low[b + 1]:
        b += 1
    if b == v.size - 1:  # no rebound seen yet: the minimum is not the collapse's
        return math.nan, math.nan
    return float(t[max(a - 1, 0)]), float(t[min(b + 1, v.size - 1)])


def first_local_peak(t, p, window: float, t_before: float) -> int | None:
    """Index of the first local maximum (over +-window) of p at t < t_before reaching half of max(p[t < t_before])."""
    t, p = np.asarray(t, float), np.asarray(p, float)
    before = np.nonzero(t < t_before)[0]
    if not before.size:
        return None
    half = 0.5 * float(np.max(p[before]))
    for i in before:
        if p[i] >= half and p[i] >= np.max(p[(np.abs(t - t[i]) <= window) & (t < t_before)]):
            return int(i)
    return None


def collapse_peaks(t, p_max, r_max, t_samples, volume_samples) -> dict[str, tuple[float, str]]:
    """Summary items of the jet and ring peaks from the every-step wall maximum (t, p_max, where r_max)
    and the sampled gas volume."""
    t, p, r = (np.asarray(a, float) for a in (t, p_max, r_max))
    nan = math.nan
    out = {"peak_wall_pressure_jet": (nan, "Pa"), "t_peak_jet": (nan, "s"), "r_peak_jet": (nan, "m"),
           "peak_wall_pressure_ring": (nan, "Pa"), "t_peak_ring": (nan, "s"), "r_peak_ring": (nan, "m"),
           "t_ring_window_start": (nan, "s"), "t_ring_window_end": (nan, "s")}
    if t.size < 3:
        return out
    t_lo, t_hi = ring_window(t_samples, volume_samples)
    out["t_ring_window_start"], out["t_ring_window_end"] = (t_lo, "s"), (t_hi, "s")
    if math.isfinite(t_lo):
        inside = np.nonzero((t >= t_lo) & (t <= t_hi))[0]
        if inside.size:
            k = int(inside[np.argmax(p[inside])])
            out.update(peak_wall_pressure_ring=(float(p[k]), "Pa"), t_peak_ring=(float(t[k]), "s"),
                       r_peak_ring=(float(r[k]), "m"))
    t_before = t_lo if math.isfinite(t_lo) else math.inf
    span = (min(t_before, float(t[-1])) - float(t[0]))
    j = first_local_peak(t, p, JET_WINDOW_FRACTION * span, t_before)
    if j is not None:
        out.update(peak_wall_pressure_jet=(float(p[j]), "Pa"), t_peak_jet=(float(t[j]), "s"),
                   r_peak_jet=(float(r[j]), "m"))
    return out


__all__ = ["collapse_peaks", "ring_window", "first_local_peak", "RING_VOLUME_FRACTION", "JET_WINDOW_FRACTION"]


#: a collapse minimum needs a real fall after the volume's peak: at least this fraction of the run's volume range
#: (peak minus the smallest finite volume).  A bubble collapsing from the start falls by its whole range (always
#: passes, as before); a bubble that grew and then ends on a plateau, or with one sample a little below its peak,
#: has given back only round-off or sampling noise of its growth (well under 1 %) and has not collapsed yet [-]
COLLAPSE_DROP_FRACTION = 0.05


def growth_peak(v) -> int | None:
    """Index of the gas volume's largest finite sample, or None with no finite sample.  A bubble released at
    high pressure (Fig. 18) or pulled by a pressure drop first grows: its collapse minimum, and any jet impact,
    come after that peak; the wall-pressure peaks before it are the release wave, and the volume minimum
    before it is the initial state.  The peak is the run's largest volume (for a driven bubble of several
    cycles: the largest cycle's, not necessarily the first; of equal samples, the first)."""
    v = np.asarray(v, dtype=float)
    live = np.flatnonzero(np.isfinite(v))
    if live.size == 0:
        return None
    return int(live[np.argmax(v[live])])


def collapse_minimum(v, drop: float = COLLAPSE_DROP_FRACTION) -> int | None:
    """Index of the smallest finite gas volume at or after the volume's peak (for a bubble that first grows:
    its collapse minimum, not the initial state); None with no finite sample, and None while the bubble has
    not collapsed: after its peak the volume never fell below the peak by ``drop`` of the run's volume range
    (peak minus the smallest finite volume) -- still growing at the end, on a plateau, or one sample just
    below the peak.  One finite sample (a fluid phase that starts just before the end) is its own minimum; a
    volume constant over two or more samples (range 0) gives its peak (the summary asks volume_varies
    first).  A run that ends while the bubble still falls reports its last sample: the collapse so far."""
    k_peak = growth_peak(v)
    if k_peak is None:
        return None
    v = np.asarray(v, dtype=float)
    finite = np.isfinite(v)
    tail = np.where(finite[k_peak:], v[k_peak:], np.inf)
    k = k_peak + int(np.argmin(tail))
    span = v[k_peak] - float(v[finite].min())
    if np.count_nonzero(finite) > 1 and v[k_peak] - v[k] < drop * span:
        return None
    return k


def collapse_window(t, v, eps: float) -> float | None:
    """The time from which the wall-centre pressure belongs to the bubble's collapse: the gas volume's peak
    (the release wave before it is no collapse load); -inf with no gas volume or one that does not vary beyond
    round-off (volume_varies: nothing to split the run at); None while the bubble has not collapsed
    (collapse_minimum is None): then the run has no collapse peak and no jet impact."""
    if v is None or not volume_varies(v, eps):
        return -math.inf
    if collapse_minimum(v) is None:
        return None
    return float(np.asarray(t, dtype=float)[growth_peak(v)])


def wall_center_items(t, pw, v, p_far: float, eps: float) -> dict[str, tuple[float, str]]:
    """The summary's wall-centre items from the sampled wall-centre pressure ``pw`` (NaN before a BEM hand-off
    is skipped), the gas volume ``v`` on the same samples (None without gas) and the far-field pressure:

    * ``t_peak_wall_center`` / ``peak_wall_center_pressure``: the largest sample at or after the gas volume's
      peak (the collapse's wall load; for a bubble that first grows, the release wave's peak before the
      volume maximum is not it); over the whole run without gas or with a volume constant to round-off;
    * ``t_jet_impact``: the first local maximum in that window above both 2 |p_far| and a quarter of
      peak_wall_center_pressure (the wall-face pressure follows the approaching jet's small pressure wiggles;
      those are not impacts); sampled series: resolution = sample spacing;
    * ``wall_center_peak_count``: how many such local maxima the window holds (only after the volume peak).

    None of them with two samples or fewer, with no finite pressure in the window, or while the bubble has not
    collapsed (collapse_minimum is None: still growing at the end, on a plateau)."""
    pw, tt = np.asarray(pw, dtype=float), np.asarray(t, dtype=float)
    if len(pw) <= 2:
        return {}
    t_after = collapse_window(tt, v, eps)
    if t_after is None:
        return {}
    live = np.isfinite(pw)  # NaN before a BEM hand-off
    pw, tt = pw[live], tt[live]
    win = np.flatnonzero(tt >= t_after)
    if win.size == 0:
        return {}
    k = int(win[np.argmax(pw[win])])
    out = {"t_peak_wall_center": (float(tt[k]), "s"), "peak_wall_center_pressure": (float(pw[k]), "Pa")}
    thr = max(2.0 * abs(p_far), 0.25 * float(pw[k]))
    peaks = [i for i in range(1, len(pw) - 1) if pw[i] >= pw[i - 1] and pw[i] > pw[i + 1] and pw[i] > thr
             and tt[i] >= t_after]
    if peaks:
        out["t_jet_impact"] = (float(tt[peaks[0]]), "s")
        out["wall_center_peak_count"] = (float(len(peaks)), "1")
    return out


def volume_varies(v, eps: float) -> bool:
    """Whether a gas-volume history has a minimum worth a time: not when two or more finite samples agree to
    1000 eps of the run's float type (a gas filling a closed domain, as in sod, keeps its volume to
    round-off, and the arg-min of round-off is noise: CUDA's and the CPU's differ); one finite sample (a
    fluid phase that starts at a hand-off just before the end) is its own minimum."""
    v = np.asarray(v, dtype=float)
    v = v[np.isfinite(v)]
    if v.size < 2:
        return v.size == 1
    return float(v.max() - v.min()) > 1000.0 * eps * float(np.abs(v).max())
