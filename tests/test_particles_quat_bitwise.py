"""rigid.py's quaternion helpers (array forms with fewer numpy calls, issue 15's host time) against the
element-by-element forms they replaced, and the cached rotation / omega of RigidBodies.

The references are the functions of main 6db2883, verbatim except for their names.  Every output element
must be bitwise equal (array_equal, no tolerance): the new forms do the same IEEE operations in the same
order (a - b written as a + (-1) b, which is the same operation), so the body trajectories do not change.
"""
from __future__ import annotations

import numpy as np
import pytest

from gpucav.particles.rigid import (RigidBodies, cross, mass_properties, quat_from_rotvec, quat_mul, quat_to_matrix,
                                    ContactParams)


def ref_quat_mul(a, b):
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = aw * bw - ax * bx - ay * by - az * bz
    out[..., 1] = aw * bx + ax * bw + ay * bz - az * by
    out[..., 2] = aw * by - ax * bz + ay * bw + az * bx
    out[..., 3] = aw * bz + ax * by - ay * bx + az * bw
    return out


def ref_cross(a, b):
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def ref_quat_to_matrix(q):
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    R = np.empty(q.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - w * z)
    R[..., 0, 2] = 2 * (x * z + w * y)
    R[..., 1, 0] = 2 * (x * y + w * z)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - w * x)
    R[..., 2, 0] = 2 * (x * z - w * y)
    R[..., 2, 1] = 2 * (y * z + w * x)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def _same(a, b):
    """Equal values, and the same memory layout: a sum or a matmul downstream adds in memory order (numpy's
    pairwise summation along a contiguous axis), so a transposed layout would change the loads' round-off."""
    return (a.shape == b.shape and a.dtype == b.dtype and a.strides == b.strides and a.flags.c_contiguous
            and np.array_equal(a, b))


@pytest.mark.parametrize("shape", [(4,), (1, 4), (3, 4), (2, 5, 4)])
def test_quaternion_helpers_bitwise(shape):
    rng = np.random.default_rng(15)
    for _ in range(100):
        scale = rng.choice([1e-9, 1.0, 1e9])
        a, b = rng.normal(size=shape) * scale, rng.normal(size=shape)
        q = a / np.linalg.norm(a, axis=-1, keepdims=True)
        assert _same(quat_to_matrix(q), ref_quat_to_matrix(q))
        assert _same(quat_to_matrix(a), ref_quat_to_matrix(a))  # not unit: the same formula
        assert _same(quat_mul(a, b), ref_quat_mul(a, b))
        assert _same(quat_mul(a[..., :1, :] if a.ndim > 1 else a, b), ref_quat_mul(a[..., :1, :] if a.ndim > 1 else a, b))
    for sa, sb in (((1, 8, 3), (1, 1, 3)), ((1, 1, 3), (1, 8, 3)), ((216, 3), (216, 3)), ((3,), (3,))):
        u, v = rng.normal(size=sa), rng.normal(size=sb) * 1e-7
        assert _same(cross(u, v), ref_cross(u, v))


def _bodies():
    props = [mass_properties("cube", 13e-6, 2500.0), mass_properties("sphere", 10e-6, 2500.0)]
    contact = ContactParams(1e5, 0.5, 0.8, 0.5, 0.3, 1.0, (1e-7, 2e-7), 0.05)
    return RigidBodies(props, [[0, 0, 6.5e-6], [30e-6, 0, 5.2e-6]], [[0.01, 0, -0.02], [0, 0, 0]],
                       quat_from_rotvec(np.array([[0.01, 0.02, 0.3], [0.0, 0.0, 0.0]])), [[1e3, -2e3, 5e2], [0, 0, 0]],
                       contact=contact)


def test_cached_rotation_and_omega_follow_the_state():
    """rotation() / omega() of the current state equal the uncached formulas after every change of q and L
    (steps, load_state_dict, an in-place edit), and are read-only (a caller writing into them fails loudly)."""
    rb = _bodies()

    def check():
        R = ref_quat_to_matrix(rb.q)
        assert _same(rb.rotation(), R)
        body = (np.swapaxes(R, 1, 2) @ rb.L[..., None])[..., 0] / rb.inertia
        assert _same(rb.omega(), (R @ body[..., None])[..., 0] * rb.ang_mask)
        assert _same(rb.omega(rb.q, rb.L), rb.omega())

    check()
    F, M = np.array([[1e-6, 0, -2e-6], [0, 0, 0]]), np.array([[0, 1e-12, 3e-13], [0, 0, 0]])
    saved = rb.state_dict()
    for _ in range(20):
        rb.advance(3e-10, F, M)
        check()
    rb.load_state_dict(saved)
    check()
    rb.q[0, 1] += 1e-3  # in place: the cache is keyed on the bytes, not on the array object
    rb.L[0, 2] *= 2.0
    check()
    with pytest.raises(ValueError):
        rb.rotation()[0, 0, 0] = 1.0
    with pytest.raises(ValueError):
        rb.omega()[0, 0] = 1.0
