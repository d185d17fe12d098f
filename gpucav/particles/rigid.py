"""Rigid bodies on a wall: mass properties, eq. 24-26 integration, penalty contact, eq. 23 friction, adhesion.

Host numpy (a run has a handful of bodies; the fluid coupling's per-point work is in Warp kernels).
State of n bodies, world frame (index a = grid axis a):

* ``x`` (n, 3) centre of mass [m], ``v`` (n, 3) its velocity [m/s];
* ``q`` (n, 4) orientation quaternion (w, x, y, z), body -> world [-];
* ``L`` (n, 3) angular momentum about the centre of mass H_G [kg m^2/s]; omega = R I^-1 R^T L [rad/s];
* ``xi`` (n, P, 3) tangential spring of each contact point (Cundall-Strack) [m].

One step of length dt (eq. 24 and 26 with the forces F and moments M about G):
v += (F / M) dt; x += v dt; H += M dt; then the orientation follows dq/dt = 1/2 (0, omega(q, H)) q with H
held, by one RK4 step (renormalised).  The translation is semi-implicit (symplectic) Euler; with no moment H
is conserved exactly and the rotational energy to O(dt^4) per step.  Contact is a penalty spring-dashpot at
each contact point (cube: its corners, sphere: its lowest point), so there is no interpenetration beyond
delta = F / k_n, and the step must resolve the contact period: dt = dt_factor sqrt(m / k_n) (see
ContactConfig).  Friction is eq. 23, mu = mu_k + (mu_s - mu_k) exp(-beta |V_rel|), applied as a tangential
spring capped at mu times the normal load (plus the adhesion load, the DMT friction law); the contact slides
while capped.  Adhesion adds a constant pull-off force F_po toward the wall at every contact point in
contact (DMT: F_po = 2 pi W R, JKR: 1.5 pi W R); a contact opens once the other forces pull harder.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# --------------------------------------------------------------------------- quaternions


# index tables of the array forms below (each output element is computed by the same float operations, in the
# same order, as the element-by-element formula in its docstring; only the number of numpy calls differs)
_QM_ROW = np.array([[1], [2], [3]])
_QM_COL = np.array([[1, 0, 3, 2], [2, 3, 0, 1], [3, 2, 1, 0]])
_QM_SIGN = np.array([[-1.0, 1.0, -1.0, 1.0], [-1.0, 1.0, 1.0, -1.0], [-1.0, -1.0, 1.0, 1.0]])


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (..., 4) quaternions (w, x, y, z):
    (aw bw - ax bx - ay by - az bz, aw bx + ax bw + ay bz - az by, aw by - ax bz + ay bw + az bx,
    aw bz + ax by - ay bx + az bw), each summed left to right (a - b is a + (-b) in IEEE arithmetic)."""
    P = a[..., :, None] * b[..., None, :]  # (..., 4, 4) products a_i b_j
    G = P[..., _QM_ROW, _QM_COL] * _QM_SIGN  # (..., 3, 4) the 2nd, 3rd and 4th terms with their signs
    # C order like the element-by-element form's np.empty: a reduction or matmul downstream sums in memory order
    return np.ascontiguousarray(((P[..., 0, :] + G[..., 0, :]) + G[..., 1, :]) + G[..., 2, :], dtype=float)


_CR_1, _CR_2 = np.array([1, 2, 0]), np.array([2, 0, 1])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis, (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0) (np.cross without its axis
    handling, which dominated a body step)."""
    # (advanced indexing puts the indexed axis first in memory: back to C order, which the sums over the
    # contact points and the quadrature points after it go by)
    return np.ascontiguousarray(a[..., _CR_1] * b[..., _CR_2] - a[..., _CR_2] * b[..., _CR_1], dtype=float)


def quat_from_rotvec(r: np.ndarray) -> np.ndarray:
    r = np.asarray(r, dtype=float)
    ang = np.linalg.norm(r, axis=-1, keepdims=True)
    s = np.where(ang > 0, np.sin(0.5 * ang) / np.where(ang > 0, ang, 1.0), 0.5)
    return np.concatenate([np.cos(0.5 * ang), s * r], axis=-1)


_QR_DA, _QR_DB = np.array([2, 1, 1]), np.array([3, 3, 2])  # diagonal: y y + z z, x x + z z, x x + y y
_QR_AI, _QR_AJ = np.array([1, 1, 2]), np.array([2, 3, 3])  # x y, x z, y z
_QR_BI, _QR_BJ = np.array([0, 0, 0]), np.array([3, 2, 1])  # w z, w y, w x
_QR_D = np.array([0, 1, 2])
_QR_PI, _QR_PJ = np.array([1, 0, 2]), np.array([0, 2, 1])  # R10, R02, R21 = 2 (a + b)
_QR_MI, _QR_MJ = np.array([0, 2, 1]), np.array([1, 0, 2])  # R01, R20, R12 = 2 (a - b)


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices (body -> world) of unit quaternions (..., 4):
    R00 = 1 - 2 (y y + z z), R11 = 1 - 2 (x x + z z), R22 = 1 - 2 (x x + y y), R01 = 2 (x y - w z),
    R10 = 2 (x y + w z), R02 = 2 (x z + w y), R20 = 2 (x z - w y), R12 = 2 (y z - w x), R21 = 2 (y z + w x)."""
    q = np.asarray(q)
    P = q[..., :, None] * q[..., None, :]  # (..., 4, 4) products q_i q_j
    a, b = P[..., _QR_AI, _QR_AJ], P[..., _QR_BI, _QR_BJ]
    R = np.empty(q.shape[:-1] + (3, 3))
    R[..., _QR_D, _QR_D] = 1 - 2 * (P[..., _QR_DA, _QR_DA] + P[..., _QR_DB, _QR_DB])
    R[..., _QR_PI, _QR_PJ] = 2 * (a + b)
    R[..., _QR_MI, _QR_MJ] = 2 * (a - b)
    return R


def rotation_angle(q: np.ndarray, q0: np.ndarray) -> np.ndarray:
    """Angle of the rotation taking q0 to q [rad] (in [0, pi])."""
    d = quat_mul(q, q0 * np.array([1.0, -1.0, -1.0, -1.0]))
    return 2.0 * np.arccos(np.clip(np.abs(d[..., 0]), 0.0, 1.0))


# --------------------------------------------------------------------------- bodies


@dataclass
class MassProperties:
    """Mass [kg] and principal body-frame inertia (3,) [kg m^2] of one body, plus its contact points."""

    mass: float
    inertia: np.ndarray
    contact_points: np.ndarray  # (P, 3) body-frame points that can touch the wall [m]; empty for a sphere
    radius: float = 0.0  # sphere radius [m] (its contact point is the lowest point x - R n)
    volume: float = 0.0  # [m^3]


def mass_properties(shape: str, size: float, density: float, geometry: str = "3d") -> MassProperties:
    """Cube (edge ``size``) or sphere (diameter ``size``); 2D planar: prisms of depth ``size`` along axis 2."""
    a = size
    if geometry == "2d_planar":
        if shape == "cube":
            V = a * a * a
            m = density * V
            c = 0.5 * a * np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=float)
            I = m * np.array([(a * a + a * a) / 12.0] * 3)  # only I_zz = m a^2 / 6 is used
            return MassProperties(m, I, c, 0.0, V)
        R = 0.5 * a
        V = math.pi * R * R * a
        m = density * V
        return MassProperties(m, np.full(3, 0.5 * m * R * R), np.zeros((0, 3)), R, V)
    if shape == "cube":
        V = a ** 3
        m = density * V
        s = np.array([-1.0, 1.0])
        c = 0.5 * a * np.array([[i, j, k] for i in s for j in s for k in s])
        return MassProperties(m, np.full(3, m * a * a / 6.0), c, 0.0, V)
    R = 0.5 * a
    V = 4.0 / 3.0 * math.pi * R ** 3
    m = density * V
    return MassProperties(m, np.full(3, 0.4 * m * R * R), np.zeros((0, 3)), R, V)


def friction_coefficient(v_rel: np.ndarray, mu_s: float, mu_k: float, beta: float) -> np.ndarray:
    """Eq. 23: mu = mu_k + (mu_s - mu_k) exp(-beta |V_rel|)."""
    return mu_k + (mu_s - mu_k) * np.exp(-beta * np.abs(v_rel))


def pull_off_force(law: str, work: float, radius: float) -> float:
    """Pull-off force of one contact [N]: DMT 2 pi W R, JKR 1.5 pi W R, none 0."""
    if law == "dmt":
        return 2.0 * math.pi * work * radius
    if law == "jkr":
        return 1.5 * math.pi * work * radius
    return 0.0


@dataclass
class ContactParams:
    stiffness: float
    damping_ratio: float
    tangential_ratio: float
    mu_s: float
    mu_k: float
    beta: float
    pull_off: tuple[float, ...]  # per body [N]
    dt_factor: float


class RigidBodies:
    """n rigid bodies above the wall x[wall_axis] = wall_position (or no wall); see the module docstring.

    ``dof`` masks: ``lin_mask`` (n, 3) and ``ang_mask`` (n, 3) of the free translation / rotation axes
    (0 for fixed bodies, planar and r-z constraints).
    """

    def __init__(self, props: list[MassProperties], x0, v0, q0, w0, *, contact: ContactParams | None,
                 wall_axis: int = 2, wall_position: float = 0.0, gravity=(0.0, 0.0, 0.0),
                 lin_mask=None, ang_mask=None):
        n = len(props)
        self._rotation: tuple[bytes, np.ndarray | None] = (b"", None)  # rotation(): (q bytes, R)
        self._omega: tuple[bytes, np.ndarray | None] = (b"", None)  # omega(): (q and L bytes, omega)
        self.props = props
        self.n = n
        self.mass = np.array([p.mass for p in props])
        self.inertia = np.array([p.inertia for p in props])
        self.x = np.array(x0, dtype=float).reshape(n, 3).copy()
        self.v = np.array(v0, dtype=float).reshape(n, 3).copy()
        self.q = np.array(q0, dtype=float).reshape(n, 4).copy()
        self.q /= np.linalg.norm(self.q, axis=1, keepdims=True)
        self.x0, self.q0 = self.x.copy(), self.q.copy()
        self.lin_mask = np.ones((n, 3)) if lin_mask is None else np.asarray(lin_mask, dtype=float)
        self.ang_mask = np.ones((n, 3)) if ang_mask is None else np.asarray(ang_mask, dtype=float)
        self.v *= self.lin_mask
        w = np.array(w0, dtype=float).reshape(n, 3) * self.ang_mask
        self.L = self._inertia_world() @ w[..., None]
        self.L = self.L[..., 0]
        self.contact = contact
        self.wall_axis = wall_axis
        self.wall_position = wall_position
        self.normal = np.eye(3)[wall_axis]
        self.gravity = np.asarray(gravity, dtype=float)
        P = max([len(p.contact_points) for p in props] + [1])
        self.P = P
        self.xi = np.zeros((n, P, 3))
        self.sliding = np.zeros(n, dtype=bool)  # some contact point capped by friction in the last step
        self.contacts = np.zeros(n, dtype=int)  # contact points touching the wall after the last step
        self.F_contact = np.zeros((n, 3))
        self.M_contact = np.zeros((n, 3))

    # ------------------------------------------------------------ kinematics
    def rotation(self) -> np.ndarray:
        """(n, 3, 3) body -> world rotations of the current orientation q; read-only, kept while q's bytes stay
        the same (a coupled step asks for it about six times at one pose)."""
        key = self.q.tobytes()
        if self._rotation[0] != key:
            R = quat_to_matrix(self.q)
            R.flags.writeable = False
            self._rotation = (key, R)
        return self._rotation[1]

    def _inertia_world(self, q=None) -> np.ndarray:
        R = quat_to_matrix(self.q if q is None else q)
        return R @ (self.inertia[:, :, None] * np.swapaxes(R, 1, 2))

    def omega(self, q=None, L=None) -> np.ndarray:
        """World angular velocity omega = R I^-1 R^T H [rad/s] (n, 3); of the current state (no q, no L): read-only,
        kept while q's and L's bytes stay the same."""
        if q is None and L is None:
            key = self.q.tobytes() + self.L.tobytes()
            if self._omega[0] != key:
                w = self._omega_of(self.rotation(), self.L)
                w.flags.writeable = False
                self._omega = (key, w)
            return self._omega[1]
        return self._omega_of(quat_to_matrix(self.q if q is None else q), self.L if L is None else L)

    def _omega_of(self, R: np.ndarray, L: np.ndarray) -> np.ndarray:
        body = (np.swapaxes(R, 1, 2) @ L[..., None])[..., 0] / self.inertia
        return (R @ body[..., None])[..., 0] * self.ang_mask

    def kinetic_energy(self) -> np.ndarray:
        return 0.5 * self.mass * (self.v ** 2).sum(1) + 0.5 * (self.omega() * self.L).sum(1)

    def contact_points_world(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(n, P, 3) contact points, their arms from G and a (n, P) validity mask."""
        R = self.rotation()
        pts = np.zeros((self.n, self.P, 3))
        ok = np.zeros((self.n, self.P), dtype=bool)
        for b, p in enumerate(self.props):
            if len(p.contact_points):
                k = len(p.contact_points)
                pts[b, :k] = p.contact_points @ R[b].T
                ok[b, :k] = True
            else:  # sphere: lowest point
                pts[b, 0] = -p.radius * self.normal
                ok[b, 0] = True
        return self.x[:, None, :] + pts, pts, ok

    def lowest_gap(self) -> np.ndarray:
        """Height of each body's lowest point above the wall [m] (negative: penetration)."""
        pts, _, ok = self.contact_points_world()
        h = pts[..., self.wall_axis] - self.wall_position
        return np.where(ok, h, np.inf).min(axis=1)

    def step_dt(self) -> float:
        """Largest body step: dt_factor sqrt(m / k_n) (math.inf without contact)."""
        if self.contact is None:
            return math.inf
        free = self.lin_mask.any(axis=1) | self.ang_mask.any(axis=1)
        if not free.any():
            return math.inf
        return self.contact.dt_factor * math.sqrt(float(self.mass[free].min()) / self.contact.stiffness)

    # ------------------------------------------------------------ contact
    def contact_forces(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Wall contact force and moment about G of every body (n, 3) each; updates the springs by dt."""
        F = np.zeros((self.n, 3))
        M = np.zeros((self.n, 3))
        self.sliding[:] = False
        self.contacts[:] = 0
        c = self.contact
        if c is None:
            return F, M
        nrm = self.normal
        pts, arm, ok = self.contact_points_world()
        w = self.omega()
        vel = self.v[:, None, :] + cross(w[:, None, :], arm)
        delta = self.wall_position - pts[..., self.wall_axis]
        touch = ok & (delta > 0)
        self.contacts[:] = touch.sum(axis=1)
        npts = np.maximum(ok.sum(axis=1), 1)
        cn = 2.0 * c.damping_ratio * np.sqrt(c.stiffness * self.mass / npts)  # (n,)
        kt = c.tangential_ratio * c.stiffness
        ct = cn * math.sqrt(c.tangential_ratio)
        vn = vel @ nrm  # (n, P) positive: moving away from the wall
        fn_spring = np.maximum(c.stiffness * delta - cn[:, None] * vn, 0.0)
        f_po = np.asarray(c.pull_off)[:, None]
        fn = np.where(touch, fn_spring - f_po, 0.0)
        vt = vel - vn[..., None] * nrm
        xi = self.xi - (self.xi @ nrm)[..., None] * nrm
        xi = np.where(touch[..., None], xi + vt * dt, 0.0)
        ft = -kt * xi - ct[:, None, None] * vt
        speed = np.linalg.norm(vt, axis=-1)
        cap = friction_coefficient(speed, c.mu_s, c.mu_k, c.beta) * (fn_spring + f_po)
        mag = np.linalg.norm(ft, axis=-1)
        slip = touch & (mag > cap)
        scale = np.where(slip, cap / np.where(mag > 0, mag, 1.0), 1.0)
        ft = np.where(touch[..., None], ft * scale[..., None], 0.0)
        xi = np.where(slip[..., None], -ft / kt, xi)
        self.xi = xi
        self.sliding[:] = (slip & (speed > 0)).any(axis=1)
        f = fn[..., None] * nrm + ft
        F = f.sum(axis=1)
        M = cross(arm, f).sum(axis=1)
        return F, M

    # ------------------------------------------------------------ stepping
    def step(self, dt: float, F_ext=None, M_ext=None) -> None:
        """One step of eq. 24-26 with external (fluid) force and moment about G held over dt."""
        Fc, Mc = self.contact_forces(dt)
        self.F_contact, self.M_contact = Fc, Mc
        F = Fc + self.mass[:, None] * self.gravity
        M = Mc.copy()
        if F_ext is not None:
            F = F + F_ext
        if M_ext is not None:
            M = M + M_ext
        self.v += (F / self.mass[:, None]) * dt * self.lin_mask
        self.x += self.v * dt
        self.L = (self.L + M * dt) * self.ang_mask
        self.q = self._rk4_orientation(dt)

    def _rk4_orientation(self, dt: float) -> np.ndarray:
        L = self.L

        def rate(q):
            w = self.omega(q / np.linalg.norm(q, axis=1, keepdims=True), L)
            return 0.5 * quat_mul(np.concatenate([np.zeros((self.n, 1)), w], axis=1), q)

        q = self.q
        k1 = rate(q)
        k2 = rate(q + 0.5 * dt * k1)
        k3 = rate(q + 0.5 * dt * k2)
        k4 = rate(q + dt * k3)
        q = q + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        return q / np.linalg.norm(q, axis=1, keepdims=True)

    def advance(self, dt: float, F_ext=None, M_ext=None) -> int:
        """Advance by dt in equal sub-steps no longer than step_dt(); returns the sub-step count."""
        h = self.step_dt()
        n = 1 if not math.isfinite(h) else max(1, int(math.ceil(dt / h - 1e-9)))
        for _ in range(n):
            self.step(dt / n, F_ext, M_ext)
        return n

    # ------------------------------------------------------------ checkpoint
    def state_dict(self) -> dict[str, np.ndarray]:
        return {"x": self.x.copy(), "v": self.v.copy(), "q": self.q.copy(), "L": self.L.copy(),
                "xi": self.xi.copy()}

    def load_state_dict(self, d: dict[str, np.ndarray]) -> None:
        for k in ("x", "v", "q", "L", "xi"):
            setattr(self, k, np.asarray(d[k], dtype=float).copy())


@dataclass
class EventLog:
    """First times [s] of sliding (slipping in contact, moved > 1e-3 sizes along the wall), rolling (tilt
    > 1e-3 rad in contact), lifting (lowest point off the wall by > 1e-3 sizes) and detachment (off by
    > detach_height sizes for > detach_duration; detach_time is when it left)."""

    size: np.ndarray
    detach_height: float
    detach_duration: float

    def __post_init__(self):
        n = len(self.size)
        self.t_slide = np.full(n, np.nan)
        self.t_roll = np.full(n, np.nan)
        self.t_lift = np.full(n, np.nan)
        self.t_detach = np.full(n, np.nan)
        self.off_since = np.full(n, np.nan)
        self.dz_max = np.zeros(n)

    def update(self, t: float, bodies: RigidBodies) -> None:
        gap = bodies.lowest_gap()
        self.dz_max = np.maximum(self.dz_max, gap)
        first = lambda arr, cond: np.where(np.isnan(arr) & cond, t, arr)  # noqa: E731
        moved = bodies.x - bodies.x0
        moved[:, bodies.wall_axis] = 0.0
        slid = np.linalg.norm(moved, axis=1) > 1e-3 * self.size
        self.t_slide = first(self.t_slide, bodies.sliding & slid & (bodies.contacts > 0))
        tilt = rotation_angle(bodies.q, bodies.q0)
        self.t_roll = first(self.t_roll, (tilt > 1e-3) & (bodies.contacts > 0))
        self.t_lift = first(self.t_lift, gap > 1e-3 * self.size)
        off = gap > self.detach_height * self.size
        self.off_since = np.where(off, np.where(np.isnan(self.off_since), t, self.off_since), np.nan)
        confirmed = np.isnan(self.t_detach) & off & (t - self.off_since > self.detach_duration)
        self.t_detach = np.where(confirmed, self.off_since, self.t_detach)  # the time it left the wall

    def state_dict(self) -> dict[str, np.ndarray]:
        return {k: getattr(self, k).copy() for k in ("t_slide", "t_roll", "t_lift", "t_detach", "off_since",
                                                     "dz_max")}

    def load_state_dict(self, d: dict[str, np.ndarray]) -> None:
        for k, v in d.items():
            setattr(self, k, np.asarray(v, dtype=float).copy())


__all__ = ["RigidBodies", "MassProperties", "ContactParams", "EventLog", "mass_properties", "friction_coefficient",
           "pull_off_force", "cross", "quat_mul", "quat_from_rotvec", "quat_to_matrix", "rotation_angle"]
