"""kernels/launch.py LaunchCache: a replayed recorded launch re-packs exactly the arguments that changed
(scalars by type and bits, arrays by identity) and the new dim, and gives what wp.launch gives (CPU)."""
import math

import numpy as np
import pytest
import warp as wp

from gpucav.kernels.launch import LaunchCache, arg_key


@wp.kernel
def _axpb(x: wp.array(dtype=wp.float64), a: wp.float64, b: wp.float64, shift: int, out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    y = x[i] * a + b
    if shift != 0:  # (+0.0 added would turn a -0.0 into +0.0)
        y = y + wp.float64(shift)
    out[i] = y


@pytest.fixture()
def packs(monkeypatch):
    """The indices re-packed through wp.Launch.set_param_at_index."""
    seen = []
    orig = wp.Launch.set_param_at_index

    def spy(self, index, value, adjoint=False):
        seen.append(index)
        return orig(self, index, value, adjoint)

    monkeypatch.setattr(wp.Launch, "set_param_at_index", spy)
    return seen


def _run(cache, dim, x, a, b, shift, out):
    cache.launch("site", _axpb, dim, inputs=[x, a, b, shift], outputs=[out], device="cpu")
    return out.numpy().copy()


def test_replay_repacks_only_changes(packs):
    n = 8
    x = wp.array(np.arange(n, dtype=np.float64) + 1.0, dtype=wp.float64, device="cpu")
    out = wp.zeros(n, dtype=wp.float64, device="cpu")
    c = LaunchCache(enabled=True)
    np.testing.assert_array_equal(_run(c, n, x, 2.0, 0.5, 0, out), np.arange(n) * 2.0 + 2.5)
    assert packs == []
    _run(c, n, x, 2.0, 0.5, 0, out)  # nothing changed: nothing re-packed
    assert packs == []
    np.testing.assert_array_equal(_run(c, n, x, 3.0, 0.5, 0, out), (np.arange(n) + 1.0) * 3.0 + 0.5)
    assert packs == [1]
    packs.clear()
    # -0.0 == 0.0 in Python, but the kernel sees the sign: x * 0.0 + (-0.0) is +0.0, x * -0.0 + -0.0 is -0.0
    r = _run(c, n, x, 0.0, -0.0, 0, out)
    assert packs == [1, 2] and not np.signbit(r).any()
    packs.clear()
    r = _run(c, n, x, -0.0, -0.0, 0, out)
    assert packs == [1] and np.signbit(r).all()
    packs.clear()
    # NaN != NaN, but the same bits pack the same: not re-packed; an int shift changes
    r = _run(c, n, x, math.nan, -0.0, 0, out)
    r = _run(c, n, x, math.nan, -0.0, 2, out)
    assert packs == [1, 3] and np.isnan(r).all()
    packs.clear()
    # a Warp scalar instance by its value; a float of the same value is another type: re-packed (same result)
    _run(c, n, x, wp.float64(1.0), wp.float64(0.0), 0, out)
    _run(c, n, x, wp.float64(1.0), wp.float64(0.0), 0, out)
    r = _run(c, n, x, 1.0, wp.float64(0.0), 0, out)
    assert packs == [1, 2, 3, 1]
    np.testing.assert_array_equal(r, np.arange(n) + 1.0)
    packs.clear()
    # an array swapped for another object (same contents or not) is re-packed
    out2 = wp.zeros(n, dtype=wp.float64, device="cpu")
    _run(c, n, x, 1.0, wp.float64(0.0), 0, out2)
    assert packs == [4]
    np.testing.assert_array_equal(out2.numpy(), np.arange(n) + 1.0)
    packs.clear()
    # a smaller dim: set_dim, the tail of out untouched
    out3 = wp.full(n, -7.0, dtype=wp.float64, device="cpu")
    r = _run(c, 3, x, 1.0, wp.float64(0.0), 0, out3)
    assert packs == [4]
    np.testing.assert_array_equal(r, [1.0, 2.0, 3.0] + [-7.0] * (n - 3))
    r = _run(c, n, x, 1.0, wp.float64(0.0), 0, out3)
    np.testing.assert_array_equal(r, np.arange(n) + 1.0)


def test_off_and_against_wp_launch():
    n = 5
    x = wp.array(np.linspace(-1.0, 1.0, n), dtype=wp.float64, device="cpu")
    want = wp.zeros(n, dtype=wp.float64, device="cpu")
    for a, b, s in [(0.3, -1e-300, 1), (1e300, 7.0, -4), (-2.5, 0.0, 0)]:
        wp.launch(_axpb, dim=n, inputs=[x, a, b, s], outputs=[want], device="cpu")
        for enabled in (True, False):
            out = wp.zeros(n, dtype=wp.float64, device="cpu")
            c = LaunchCache(enabled=enabled)
            _run(c, n, x, 1.0, 1.0, 0, out)
            np.testing.assert_array_equal(_run(c, n, x, a, b, s, out).view(np.int64), want.numpy().view(np.int64))


def test_switch_and_keys(monkeypatch):
    monkeypatch.setenv("GPUCAV_RECORDED_LAUNCHES", "0")
    assert not LaunchCache().enabled
    monkeypatch.setenv("GPUCAV_RECORDED_LAUNCHES", "1")
    assert LaunchCache().enabled
    assert arg_key(0.0) != arg_key(-0.0) and arg_key(math.nan) == arg_key(math.nan)
    assert arg_key(1) != arg_key(1.0) and arg_key(True) != arg_key(1)
    assert arg_key(wp.vec3(1.0, 2.0, 3.0)) != arg_key(wp.vec3(1.0, 2.0, 3.0))  # may change in place: always re-packed


def test_an_empty_launch_first_is_a_no_op_then_records():
    """dim 0 at a site's first call: wp.launch records nothing (it returns None) and runs nothing; the cache
    does the same instead of failing, and the site records at its first non-empty launch (review, 2026-12-25:
    FluidCoupling.sample with no probes)."""
    x = wp.array(np.arange(3.0), dtype=wp.float64, device="cpu")
    out = wp.zeros(3, dtype=wp.float64, device="cpu")
    c = LaunchCache(enabled=True)
    _run(c, 0, x, 2.0, 1.0, 0, out)
    assert "site" not in c._sites
    np.testing.assert_array_equal(out.numpy(), np.zeros(3))
    np.testing.assert_array_equal(_run(c, 3, x, 2.0, 1.0, 0, out), np.array([1.0, 3.0, 5.0]))
    assert "site" in c._sites
