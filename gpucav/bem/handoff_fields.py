"""The axisymmetric BEM's hand-off state for the compressible solver (gpucav.contracts.HandoffState).

* ``handoff_state(sol, ev, js, ...)``: the state of the solver at its present nodes (the field
  evaluator, the surface data, and the meridian spline sampled densely so that the fluid needs no
  BEM code: ``bubble_polygon`` and ``surface_samples``), and the gas reference (p_gas0, V0, p_v).
* ``state_from_nodes(case, r, z, phi, t, R_max)``: the same state rebuilt from stored meridian
  nodes, so a saved BEM state (a test fixture, a checkpoint) can start the compressible solver
  without re-running the BEM.
* ``handoff_ready(module)``: whether a module's hand-off trigger has fired.
"""
from __future__ import annotations

import numpy as np

from ..contracts import HandoffState
from ..driving import driving_pressure
from .axisym import AxisymmetricBubble, BubblePhysics, Numerics, field_eval
from .jet import JetState, jet_state
from .meridian import Meridian
from .physics import resolve_physics

SPLINE_POINTS_PER_ELEMENT = 24  # polygon / surface-sample resolution of the meridian spline


def handoff_ready(module) -> bool:
    fn = getattr(module, "handoff_ready", None)
    if callable(fn):
        return bool(fn())
    return module.handoff_state() is not None


def bubble_polygon(r: np.ndarray, z: np.ndarray, per_element: int = SPLINE_POINTS_PER_ELEMENT):
    """Dense (r, z) polygon of the meridian spline, pole far from the wall first, closed along the axis."""
    geo = Meridian(np.asarray(r, float), np.asarray(z, float))
    t = np.linspace(0.0, 1.0, per_element, endpoint=False)
    xi = np.concatenate([geo.element_points(t).ravel(), geo.xi[-1:]])
    pr, pz = geo.sr(xi), geo.sz(xi)
    pr = np.maximum(pr, 0.0)
    pr[0] = pr[-1] = 0.0
    return pr, pz


def surface_samples(r, z, u_r, u_z, per_element: int = SPLINE_POINTS_PER_ELEMENT):
    """Dense surface points (k, 2), their velocity (k, 2) (nodes linearly interpolated) and element length (k,)."""
    geo = Meridian(np.asarray(r, float), np.asarray(z, float))
    t = np.linspace(0.0, 1.0, per_element, endpoint=False)
    e = np.repeat(np.arange(geo.seg.size), t.size)
    tt = np.tile(t, geo.seg.size)
    xi = geo.xi[e] + geo.seg[e] * tt
    ur, uz = np.asarray(u_r, float), np.asarray(u_z, float)
    vr = (1 - tt) * ur[e] + tt * ur[e + 1]
    vz = (1 - tt) * uz[e] + tt * uz[e + 1]
    return np.c_[np.maximum(geo.sr(xi), 0.0), geo.sz(xi)], np.c_[vr, vz], geo.seg[e]


def handoff_state(sol, ev, js: JetState, *, t: float, R_eq: float, R_max: float, phys: BubblePhysics,
                  n_gauss: int) -> HandoffState:
    """The hand-off state of a solver: ``sol`` its field_solution(ev), ``ev`` its current() evaluation."""

    def field(points):
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        return field_eval(sol, pts[:, 0], pts[:, 1], rho=phys.rho, wall=phys.wall, n_gauss=n_gauss)

    geo = sol[0]
    r, z, u_r, u_z = geo.r.copy(), geo.z.copy(), ev.ur.copy(), ev.uz.copy()
    pr, pz = bubble_polygon(r, z)
    sp, sv, seg = surface_samples(r, z, u_r, u_z)
    return HandoffState(t=float(t), r=r, z=z, phi=sol[1].copy(), dphi_dn=sol[2].copy(), dphi_dt=sol[3].copy(),
                        u_r=u_r, u_z=u_z, p_bubble=ev.p_bubble, p_inf=ev.p_inf, R_eq=R_eq, R_max=float(R_max),
                        jet_tip_velocity=js.tip_velocity, jet_gap=js.gap, field=field, polygon_r=pr, polygon_z=pz,
                        surface_points=sp, surface_velocity=sv, surface_element_length=seg,
                        p_gas0=phys.p_gas0, V0=phys.V0, p_vapor=phys.p_vapor)


def state_from_nodes(case, r, z, phi, t: float, R_max: float) -> HandoffState:
    """Hand-off state (as BemModule.handoff_state) for the bubble of ``case.bem`` with these nodes."""
    b = case.bem
    phys = resolve_physics(case)
    num = Numerics(n_gauss=b.quad_points, phi_step=b.phi_step, move_step=b.move_step)
    s = AxisymmetricBubble(r, z, phi, phys, lambda tt: float(driving_pressure(case.driving, tt)), num)
    s.t = float(t)
    ev = s.current()
    sol = s.field_solution(ev)
    R_eq = s.equivalent_radius(ev)
    js = jet_state(ev.geo, ev.uz[0], b.jet_threshold, R_eq)
    return handoff_state(sol, ev, js, t=t, R_eq=R_eq, R_max=R_max, phys=phys, n_gauss=b.quad_points)


__all__ = ["handoff_ready", "handoff_state", "state_from_nodes", "bubble_polygon", "surface_samples",
           "SPLINE_POINTS_PER_ELEMENT"]
