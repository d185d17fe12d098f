"""The device clock: eq. 22 dt and the simulated time in one float64 array, no host round trip per step.

``clock`` (float64, CLOCK_SIZE entries, indices below) holds what the host loop
(gpucav/simulation.py) would hold for one fluid-only stretch of steps: the time t, the step's dt, the
loop's end time t_end, the next output event t_event, dt_max, the loop tolerance tol, the CFL number,
the viscous factor 2 D (0: no viscous limit), the count of steps taken and a blow-up flag.  Per step:

    clock_set_dt   dt = min(dt_max, t_end - t, t_event - t, CFL / rate, CFL / (2 D nu_rate))
                   in the host loop's order (Python's min keeps the first of equal values and skips
                   NaN the same way); dt = 0 (an idle step) once t >= t_end - tol, t_event <= t + tol
                   (the host would fire an event first) or after a blow-up; a dt that is not finite and
                   positive sets BAD (and the dt in BAD_DT) and idles the rest;
    stage kernels  read dt = real(clock[DT]) and do nothing when it is 0 (kernels/fluid/update.py,
                   fused.py, relax.py: ``use_clock``);
    clock_advance  dt_history[steps] = dt, t += dt, steps += 1 when dt > 0 (the host replays the dt sequence
                   to stand-alone modules, e.g. the spherical-bubble ODE, after the run of steps).

The far-field radiation memory (kernels/fluid/boundary.py advance_far_field) takes its forward-Euler step
from the clock too: at a fill of stage time t_s = t + c dt it integrates over t_s - MEM_T when t_s > MEM_T
(MEM_T: the latest fill time, NaN: none yet) and ``clock_memory_time`` then stores t_s, as the host does
with Boundaries.memory_time.

The arithmetic is the host's, in float64 (t, t_end - t, CFL / rate), so a device-clock run takes the
same dt sequence bit for bit.  Idle steps let a CUDA graph of K steps end at an output time: the steps
after it do nothing.
"""

import warp as wp

T, DT, T_END, T_EVENT, DT_MAX, TOL, CFL, VISC, STEPS, BAD, BAD_DT, MEM_T = range(12)
CLOCK_SIZE = 12


def build(real, ns) -> None:
    Vec = wp.array(dtype=real)
    Clock = wp.array(dtype=wp.float64)
    ns.CLOCK_SIZE = CLOCK_SIZE

    @wp.kernel(module=ns.module, enable_backward=False)
    def clock_set_dt(rate: Vec, nu_rate: Vec, clock: Clock):
        """clock[DT] = this step's dt (0: idle) from the signal rate max (|u| + c) / dx and nu / dx^2 (one thread)."""
        t = clock[T]
        tol = clock[TOL]
        dt = wp.float64(0.0)
        if clock[BAD] == wp.float64(0.0) and t < clock[T_END] - tol and not (clock[T_EVENT] <= t + tol):
            cfl = clock[CFL]
            r = wp.float64(rate[0])
            f = wp.float64(wp.inf)
            if r > wp.float64(0.0):
                f = cfl / r
            if clock[VISC] > wp.float64(0.0):
                nu = wp.float64(nu_rate[0])
                if nu > wp.float64(0.0):
                    lim = cfl / (clock[VISC] * nu)
                    if lim < f:
                        f = lim
            m = clock[DT_MAX]
            c = clock[T_END] - t
            if c < m:
                m = c
            c = clock[T_EVENT] - t
            if c < m:
                m = c
            if f < m:
                m = f
            if m > wp.float64(0.0) and wp.isfinite(m):
                dt = m
            else:
                clock[BAD] = wp.float64(1.0)
                clock[BAD_DT] = m
        clock[DT] = dt

    @wp.kernel(module=ns.module, enable_backward=False)
    def clock_advance(clock: Clock, dt_history: Clock):
        """dt_history[steps] = dt, t += dt and one more step, unless the step was idle (one thread)."""
        dt = clock[DT]
        if dt > wp.float64(0.0):
            n = int(clock[STEPS])
            if n < dt_history.shape[0]:
                dt_history[n] = dt
            clock[T] = clock[T] + dt
            clock[STEPS] = clock[STEPS] + wp.float64(1.0)

    @wp.func
    def clock_memory_step(clock: Clock, stage_c: wp.float64):
        """(dt of the radiation memory as the host's Boundaries.fill takes it, 1 if the rate is stored) at the
        fill of stage time t + c dt."""
        ts = clock[T] + stage_c * clock[DT]
        last = clock[MEM_T]
        dtm = wp.float64(0.0)
        store = int(1)
        if not wp.isnan(last):
            if ts > last:
                dtm = ts - last
            if ts < last:
                store = 0
        return dtm, store

    @wp.kernel(module=ns.module, enable_backward=False)
    def clock_memory_time(clock: Clock, stage_c: wp.float64):
        """MEM_T = t + c dt after a fill that stored the memory rate (one thread)."""
        ts = clock[T] + stage_c * clock[DT]
        last = clock[MEM_T]
        if wp.isnan(last) or ts >= last:
            clock[MEM_T] = ts

    ns.clock_set_dt, ns.clock_advance = clock_set_dt, clock_advance
    ns.clock_memory_step, ns.clock_memory_time = clock_memory_step, clock_memory_time
