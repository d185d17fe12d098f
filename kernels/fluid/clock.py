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
    clock_advance  t += dt, steps += 1 when dt > 0.

The arithmetic is the host's, in float64 (t, t_end - t, CFL / rate), so a device-clock run takes the
same dt sequence bit for bit.  Idle steps let a CUDA graph of K steps end at an output time: the steps
after it do nothing.
"""

import warp as wp

T, DT, T_END, T_EVENT, DT_MAX, TOL, CFL, VISC, STEPS, BAD, BAD_DT = range(11)
CLOCK_SIZE = 11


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
    def clock_advance(clock: Clock):
        """t += dt and one more step, unless the step was idle (one thread)."""
        dt = clock[DT]
        if dt > wp.float64(0.0):
            clock[T] = clock[T] + dt
            clock[STEPS] = clock[STEPS] + wp.float64(1.0)

    ns.clock_set_dt, ns.clock_advance = clock_set_dt, clock_advance
