"""Full-3D boundary element bubble (triangular panels), optional wall and shear flow.

Physics (paper eq. 1-6, 9-10). The bubble flow potential phi_b is harmonic in
the liquid, vanishes at infinity and has dphi_b/dz = 0 on the wall z = 0
(image Green's function). On the bubble surface the boundary integral
equation (eq. 2) with linear panels (:mod:`gpucav.kernels.bem.influence`)

    G q = (H - diag(c)) phi,    q = dphi_b/dn (n out of the bubble)

gives q from phi. The nodal bubble-flow velocity is u_b = q n + grad_s phi
(local quadric fits, :mod:`gpucav.bem.mesh3d`). With a basic flow V_bas(x)
parallel to the wall (eq. 7-8) the nodes move with the total liquid velocity
w = u_b + V_bas and, by eq. 10 with the basic-flow pressure equal to p_inf,

    D phi_b / Dt = |u_b|^2 / 2 + (p_inf(t) - p_l) / rho,
    p_l = p_v + p_g0 (V0 / V)^k - sigma C           (eq. 5-6)

(without shear this is eq. 3-4; gravity is neglected at these sizes).
Time integration: Heun (RK2) with an adaptive step, tangential mesh
relaxation each step and an optional Taubin filter against sawtooth.
The Simulation adapter around it is :class:`gpucav.bem.module3d.Bem3DModule`
(used when ``case.bem.geometry`` is '3d').

All quantities SI: lengths m, times s, pressures Pa, phi m^2/s.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable

import numpy as np
import warp as wp

from ..kernels.bem import influence
from . import mesh3d
from .shear import blasius_velocity

log = logging.getLogger(__name__)

PressureFn = Callable[[float], float]
FlowFn = Callable[[np.ndarray], np.ndarray]


@dataclass
class _Eval:
    """Everything derived from (nodes, phi, t) in one right-hand-side evaluation."""

    normals: np.ndarray  # (N, 3) outward unit normals
    curvature: np.ndarray  # (N,) div n [1/m]
    q: np.ndarray  # (N,) dphi_b/dn [m/s]
    u_b: np.ndarray  # (N, 3) bubble-flow velocity [m/s]
    w: np.ndarray  # (N, 3) node velocity = total liquid velocity [m/s]
    dphi: np.ndarray  # (N,) D phi_b / Dt [m^2/s^2]
    volume: float  # [m^3]
    p_gas: float  # [Pa]
    mids: np.ndarray  # (M, 3, 3) panel edge points (curved or chord midpoints) [m]


def _mids_array(nodes, tris, mids, device):
    if mids is None:
        mids = mesh3d.flat_edge_points(nodes, tris)
    return wp.array(np.ascontiguousarray(mids, np.float64), dtype=wp.vec3d, device=device)


def assemble_influence_warp(nodes: np.ndarray, tris: np.ndarray, wall: bool, device: str = "cpu",
                            mids: np.ndarray | None = None):
    """(G, H, hsum) from the Warp kernel on ``device`` (a Warp device string).

    ``mids`` (M, 3, 3): edge points of the curved panels (:func:`mesh3d.edge_points`);
    None gives flat panels."""
    n, m = len(nodes), len(tris)
    x = wp.array(np.ascontiguousarray(nodes, np.float64), dtype=wp.vec3d, device=device)
    t = wp.array(np.ascontiguousarray(tris, np.int32), dtype=wp.vec3i, device=device)
    g = wp.zeros((n, n), dtype=wp.float64, device=device)
    h = wp.zeros((n, n), dtype=wp.float64, device=device)
    hs = wp.zeros(n, dtype=wp.float64, device=device)
    wp.launch(influence.assemble_influence, dim=(n, m), inputs=[x, t, _mids_array(nodes, tris, mids, device), int(wall)],
              outputs=[g, h, hs], device=device)
    return g.numpy(), h.numpy(), hs.numpy()


def evaluate_field_warp(nodes, tris, phi, q, points, wall: bool, step: float, device: str = "cpu",
                        mids: np.ndarray | None = None) -> np.ndarray:
    """(P, 4) array of (phi_b, u_b) at liquid points from the Warp kernel (``mids`` as in
    :func:`assemble_influence_warp`)."""
    pts = np.atleast_2d(np.asarray(points, np.float64))
    out = wp.zeros((len(pts), 4), dtype=wp.float64, device=device)
    wp.launch(
        influence.evaluate_field,
        dim=(len(pts), len(tris)),
        inputs=[
            wp.array(np.ascontiguousarray(nodes, np.float64), dtype=wp.vec3d, device=device),
            wp.array(np.ascontiguousarray(tris, np.int32), dtype=wp.vec3i, device=device),
            _mids_array(nodes, tris, mids, device),
            wp.array(np.ascontiguousarray(phi, np.float64), dtype=wp.float64, device=device),
            wp.array(np.ascontiguousarray(q, np.float64), dtype=wp.float64, device=device),
            wp.array(pts, dtype=wp.vec3d, device=device),
            int(wall),
            float(step),
        ],
        outputs=[out],
        device=device,
    )
    return out.numpy()


@dataclass(frozen=True)
class JetInfo:
    """Re-entrant jet diagnostics (see :meth:`Bem3DSolver.jet`). SI units."""

    tip_index: int  # node at the jet tip
    tip_position: np.ndarray  # (3,) [m]
    tip_velocity: np.ndarray  # (3,) total liquid velocity at the tip [m/s]
    v_mom: float  # momentum-averaged jet speed, eq. 33 (approximation) [m/s]
    direction: np.ndarray  # (3,) unit vector of the tip velocity (the jet axis)
    angle_deg: float  # angle between the jet and the wall normal -z [deg]
    gap: float  # distance from the tip to the opposite bubble side along the tip velocity [m]
    node_count: int  # nodes in the jet region


class Bem3DSolver:
    """Triangular-panel potential-flow bubble, optionally above a rigid wall z = 0.

    Keyword arguments (SI):
      R0: initial radius [m]; centre: (x, y, z) of the initial sphere [m];
      wall: rigid wall at z = 0 by the image method (centre z must exceed R0);
      p_gas0: gas pressure at the initial volume [Pa]; polytropic_k: k of eq. 6;
      p_vapour [Pa]; surface_tension [N/m]; rho: liquid density [kg/m^3];
      p_inf: far-field pressure p_inf(t) [Pa]; V_bas: basic flow V_bas(x)
      (x (P,3) -> (P,3) [m/s]), parallel to the wall, or None;
      mesh_frequency: icosphere frequency (10 f^2 + 2 nodes; 6 -> 362 nodes);
      cfl: node displacement per step as a fraction of the shortest edge;
      dt_max [s]; relax: tangential relaxation weight per step;
      smooth_every: Taubin filter on phi and normal displacement every n steps
      (0 = off); jet_threshold: a concave region counts as a jet once its tip
      moves inward faster than this multiple of the mean inward normal speed;
      device: Warp device string for the influence kernels.
    """

    def __init__(
        self,
        *,
        R0: float,
        centre: tuple[float, float, float],
        p_gas0: float,
        p_inf: PressureFn,
        wall: bool = True,
        polytropic_k: float = 1.4,
        p_vapour: float = 0.0,
        surface_tension: float = 0.0,
        rho: float = 998.0,
        V_bas: FlowFn | None = None,
        mesh_frequency: int = 6,
        cfl: float = 0.2,
        dt_max: float = np.inf,
        relax: float = 0.1,
        smooth_every: int = 0,
        jet_threshold: float = 1.5,
        curved: bool = True,
        device: str = "cpu",
        t0: float = 0.0,
    ) -> None:
        problems = []
        if R0 <= 0:
            problems.append(f"R0: must be > 0, got {R0}")
        if wall and centre[2] <= R0:
            problems.append(f"centre: z must exceed R0 with a wall at z=0, got z={centre[2]} R0={R0}")
        if p_gas0 < 0 or rho <= 0 or polytropic_k <= 0:
            problems.append("p_gas0 >= 0, rho > 0 and polytropic_k > 0 are required")
        if problems:
            raise ValueError("; ".join(problems))
        unit, tris = mesh3d.icosphere(mesh_frequency)
        self.topo = mesh3d.Topology.build(tris, len(unit))
        self.tris = self.topo.tris
        self.R0 = float(R0)
        self.wall = bool(wall)
        self.p_gas0, self.k, self.p_v = float(p_gas0), float(polytropic_k), float(p_vapour)
        self.sigma, self.rho = float(surface_tension), float(rho)
        self.p_inf, self.V_bas = p_inf, V_bas
        self.cfl, self.dt_max, self.relax = float(cfl), float(dt_max), float(relax)
        self.smooth_every, self.jet_threshold = int(smooth_every), float(jet_threshold)
        self.device = device
        self.curved = bool(curved)
        self.t = float(t0)
        self.step_count = 0
        self.nodes = np.asarray(centre, float)[None, :] + self.R0 * unit
        self.phi = np.zeros(len(unit))
        self.V0 = self._geometry(self.nodes)[3]
        self._prev: tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        self._jet_gap = np.inf  # last jet gap seen by jet() [m]
        self._ev = self._evaluate(self.nodes, self.phi, self.t)

    # ---------------------------------------------------------------- physics
    def _geometry(self, nodes: np.ndarray, phi: np.ndarray | None = None):
        """(normals, curvature, grad_s phi, volume, panel edge points) of a node set."""
        normals, curv, grad = mesh3d.local_fit(nodes, self.topo, phi)
        if self.curved:
            mids = mesh3d.edge_points(nodes, normals, self.tris)
            vol = mesh3d.patch_volume(nodes, self.tris, mids)
        else:
            mids = mesh3d.flat_edge_points(nodes, self.tris)
            vol = mesh3d.volume(nodes, self.tris)
        return normals, curv, grad, vol, mids

    def _solve_q(self, nodes: np.ndarray, phi: np.ndarray, mids: np.ndarray) -> np.ndarray:
        g, h, hs = assemble_influence_warp(nodes, self.tris, self.wall, self.device, mids)
        c = 4.0 * np.pi + hs
        h[np.diag_indices_from(h)] -= c
        return np.linalg.solve(g, h @ phi)

    def _basic_flow(self, x: np.ndarray) -> np.ndarray:
        return np.zeros_like(x) if self.V_bas is None else np.asarray(self.V_bas(x), float)

    def _evaluate(self, nodes: np.ndarray, phi: np.ndarray, t: float) -> _Eval:
        normals, curv, grad, vol, mids = self._geometry(nodes, phi)
        q = self._solve_q(nodes, phi, mids)
        u_b = q[:, None] * normals + grad
        if not np.isfinite(vol) or vol <= 0:
            raise FloatingPointError(f"bem3d: non-positive volume {vol} at t={t}")
        p_gas = self.p_gas0 * (self.V0 / vol) ** self.k
        p_l = self.p_v + p_gas - self.sigma * curv
        dphi = 0.5 * np.einsum("ij,ij->i", u_b, u_b) + (self.p_inf(t) - p_l) / self.rho
        w = u_b + self._basic_flow(nodes)
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(dphi))):
            raise FloatingPointError(f"bem3d: NaN/Inf in the surface velocity at t={t}")
        return _Eval(normals, curv, q, u_b, w, dphi, vol, p_gas, mids)

    def max_dt(self) -> float:
        """Adaptive step [s]: node travel <= cfl * shortest edge, and the same
        bound with the speed scale sqrt(|D phi/Dt|) (covers starts from rest)."""
        ev = self._ev
        h = mesh3d.min_edge(self.nodes, self.topo)
        speed = max(np.linalg.norm(ev.w, axis=1).max(), np.sqrt(np.abs(ev.dphi).max()), 1e-30)
        return min(self.cfl * h / speed, self.dt_max)

    def step(self, dt: float) -> None:
        """Advance by dt with Heun's method, then regularise the mesh."""
        self._prev = (self.t, self.nodes.copy(), self.phi.copy(), self._ev.q.copy(), self._ev.mids.copy())
        e1 = self._ev
        x1 = self.nodes + dt * e1.w
        p1 = self.phi + dt * e1.dphi
        e2 = self._evaluate(x1, p1, self.t + dt)
        # node velocity w differs from u_b by V_bas, which carries phi_b with it:
        # D phi_b/Dt along w = |u_b|^2/2 + (p_inf - p_l)/rho (eq. 10), already in dphi.
        self.nodes = self.nodes + 0.5 * dt * (e1.w + e2.w)
        self.phi = self.phi + 0.5 * dt * (e1.dphi + e2.dphi)
        self.t += dt
        self.step_count += 1
        self._regularise()
        self._ev = self._evaluate(self.nodes, self.phi, self.t)

    def _regularise(self) -> None:
        normals, _, grad = mesh3d.local_fit(self.nodes, self.topo, self.phi)
        if self.relax > 0:
            dx = mesh3d.relax_tangential(self.nodes, normals, self.topo, self.relax)
            self.nodes = self.nodes + dx
            self.phi = self.phi + np.einsum("ij,ij->i", grad, dx)
        if self.smooth_every and self.step_count % self.smooth_every == 0:
            self.phi = mesh3d.taubin_smooth(self.phi, self.topo)
            sm = mesh3d.taubin_smooth(self.nodes, self.topo)
            dn = np.einsum("ij,ij->i", sm - self.nodes, normals)
            self.nodes = self.nodes + dn[:, None] * normals

    def advance(self, t_end: float, callback: Callable[["Bem3DSolver"], bool] | None = None, max_steps: int = 100000) -> None:
        """Step until t_end (or until callback(self) returns True)."""
        for _ in range(max_steps):
            if self.t >= t_end * (1 - 1e-12):
                return
            self.step(min(self.max_dt(), t_end - self.t))
            if callback is not None and callback(self):
                return

    # ------------------------------------------------------------ diagnostics
    @property
    def volume(self) -> float:  # [m^3]
        return self._ev.volume

    def equivalent_radius(self) -> float:
        """(3 V / 4 pi)^(1/3) [m] of the polyhedral surface."""
        return (3.0 * self._ev.volume / (4.0 * np.pi)) ** (1.0 / 3.0)

    def centroid(self) -> np.ndarray:
        """Volume centroid [m]."""
        return mesh3d.volume_centroid(self.nodes, self.tris)

    @property
    def p_gas(self) -> float:
        return self._ev.p_gas

    @property
    def velocity(self) -> np.ndarray:
        """(N, 3) node velocity (total liquid velocity) [m/s]."""
        return self._ev.w

    def kelvin_impulse(self) -> np.ndarray:
        """Kelvin impulse of the bubble flow, -rho int phi_b n dS [N s]."""
        nrm, area = mesh3d.panel_normals_areas(self.nodes, self.tris)
        phim = self.phi[self.tris].mean(axis=1)
        return -self.rho * (phim[:, None] * nrm * area[:, None]).sum(axis=0)

    def min_wall_gap(self) -> float:
        """Smallest node height above the wall [m] (inf without a wall)."""
        return float(self.nodes[:, 2].min()) if self.wall else np.inf

    def inverted_panels(self) -> int:
        """Panels whose chord normal opposes the mean fitted normal of their nodes: the mesh has
        folded (typically the jet tip crossing the far side, or a sliver near impact)."""
        return mesh3d.inverted_panels(self.nodes, self.tris, self._ev.normals)

    def jet(self) -> JetInfo | None:
        """Detect a re-entrant jet and its momentum-averaged velocity (eq. 33).

        Detection: the connected concave region (curvature < 0) around the node
        moving inward fastest, once that speed exceeds ``jet_threshold`` x the
        mean |normal speed| (:func:`mesh3d.jet_region`); the tip direction
        d = tip velocity / |tip velocity|.
        Jet volume (as the axisymmetric solver defines it): the liquid between
        the involuted surface and the lid plane through the rim, the crest
        reached by climbing from the tip against d. Eq. 33 is evaluated
        without interior velocities by Gauss' theorem, int_V grad(phi) dV =
        closed-surface int phi nu dS (surface panels exactly, lid by a 3-point
        fan rule with phi from the field representation):
        V_mom = (int_V u_b . d dV) / V + V_bas(lid centre) . d; NaN while the
        dimple is shallower than 2% of R_eq (the axisymmetric solver's rule).
        Like the paper's curve it jumps when nodes join the region.
        """
        ev = self._ev
        # (the optional "moving toward the centroid" filter of jet_region is not used: a late
        # jet tip has passed the centroid and would be rejected)
        found = mesh3d.jet_region(self.topo, ev.normals, ev.curvature, ev.w, self.jet_threshold)
        if found is None:
            return None
        tip, jn = found
        wt = ev.w[tip]
        d = wt / max(np.linalg.norm(wt), 1e-300)
        far = ~np.any(self.tris == tip, axis=1)
        gap = float(mesh3d.ray_hits(self.nodes[tip], d, self.nodes, self.tris[far]).min())
        if not np.isfinite(gap) and self._jet_gap < 0.25 * self.equivalent_radius():
            gap = 0.0  # the ray misses because the tip went through the far side: impact
        self._jet_gap = gap
        v_mom, e = self._momentum_average(tip, d)
        angle = float(np.degrees(np.arccos(np.clip(-e[2], -1.0, 1.0))))
        return JetInfo(tip, self.nodes[tip].copy(), wt.copy(), v_mom, e, angle, gap, len(jn))

    def _momentum_average(self, tip: int, d: np.ndarray) -> tuple[float, np.ndarray]:
        """(V_mom along d, d) by Gauss' theorem over the jet volume (see :meth:`jet`)."""
        h = -self.nodes @ d  # height against the jet
        r1, m1 = self.topo.ring1, self.topo.ring1_mask
        inside = np.zeros(len(self.nodes), bool)
        inside[tip] = True
        front = [tip]
        while front:
            nxt = []
            for i in front:
                for j in r1[i][m1[i]]:
                    if not inside[j] and h[j] >= h[i]:
                        inside[j] = True
                        nxt.append(int(j))
            front = nxt
        panels = np.all(inside[self.tris], axis=1)
        if panels.sum() < 3:
            return float("nan"), d
        tp = self.tris[panels]
        nrm, area = mesh3d.panel_normals_areas(self.nodes, tp)
        ndd = nrm @ d
        # boundary edges of the region's panels (used once), oriented as in their panel
        edges = np.concatenate([tp[:, [0, 1]], tp[:, [1, 2]], tp[:, [2, 0]]])
        key = np.sort(edges, axis=1)
        _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        rim_edges = edges[cnt[inv.ravel()] == 1]
        if len(rim_edges) < 3:
            return float("nan"), d
        rim_nodes = np.unique(rim_edges)
        h_rim = h[rim_nodes].mean()
        if h_rim - h[tip] < 0.02 * self.equivalent_radius():
            return float("nan"), d  # dimple too shallow: V is a small difference of large terms
        # project the rim onto the lid plane h = h_rim and fan-triangulate from its centroid
        proj = self.nodes + (h[:, None] - h_rim) * d[None, :]
        cen = proj[rim_nodes].mean(axis=0)
        a, b = proj[rim_edges[:, 0]], proj[rim_edges[:, 1]]
        fan_area = 0.5 * np.abs(np.cross(a - cen, b - cen) @ d)
        pts = np.concatenate([(4 * cen + a + b) / 6, (cen + 4 * a + b) / 6, (cen + a + 4 * b) / 6])
        step = 1e-3 * self.R0
        phi_lid = evaluate_field_warp(self.nodes, self.tris, self.phi, self._ev.q, pts, self.wall, step,
                                      self.device, self._ev.mids)[:, 0].reshape(3, -1).mean(axis=0)
        lid_area = fan_area.sum()
        ph = self.phi[tp].mean(axis=1)
        zeta = h[tp].mean(axis=1)
        volume = h_rim * lid_area + np.sum(zeta * ndd * area)
        if not volume > 0:
            return float("nan"), d
        mom = -np.sum(phi_lid * fan_area) - np.sum(ph * ndd * area)
        vb = self._basic_flow(cen[None, :])[0] @ d
        return float(mom / volume + vb), d

    # ------------------------------------------------------------ field points
    def field_velocity(self, points: np.ndarray, fd_step: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(phi_b (P,), total velocity (P, 3)) at liquid points (not on the surface)."""
        step = fd_step or 1e-3 * self.R0
        out = evaluate_field_warp(self.nodes, self.tris, self.phi, self._ev.q, points, self.wall, step, self.device,
                                  self._ev.mids)
        pts = np.atleast_2d(points)
        return out[:, 0], out[:, 1:] + self._basic_flow(pts)

    def field_pressure(self, points: np.ndarray) -> np.ndarray:
        """Liquid pressure [Pa] by the unsteady Bernoulli equation (eq. 10 form):
        p = p_inf - rho (dphi_b/dt + |u_b|^2/2 + V_bas . u_b); dphi_b/dt is the
        backward difference against the state before the last step (zero-order
        before the first step)."""
        pts = np.atleast_2d(np.asarray(points, float))
        step = 1e-3 * self.R0
        out = evaluate_field_warp(self.nodes, self.tris, self.phi, self._ev.q, pts, self.wall, step, self.device,
                                  self._ev.mids)
        phi, u_b = out[:, 0], out[:, 1:]
        dphidt = np.zeros(len(pts))
        if self._prev is not None:
            t0, x0, f0, q0, m0 = self._prev
            old = evaluate_field_warp(x0, self.tris, f0, q0, pts, self.wall, step, self.device, m0)
            dphidt = (phi - old[:, 0]) / (self.t - t0)
        vb = self._basic_flow(pts)
        kin = 0.5 * np.einsum("ij,ij->i", u_b, u_b) + np.einsum("ij,ij->i", vb, u_b)
        return self.p_inf(self.t) - self.rho * (dphidt + kin)

    def state_dict(self) -> dict[str, np.ndarray]:
        d = {"t": np.array(self.t), "step_count": np.array(self.step_count), "nodes": self.nodes.copy(),
             "phi": self.phi.copy(), "tris": self.tris.copy(), "V0": np.array(self.V0),
             "jet_gap": np.array(self._jet_gap)}
        if self._prev is not None:
            d.update(prev_t=np.array(self._prev[0]), prev_nodes=self._prev[1], prev_phi=self._prev[2], prev_q=self._prev[3],
                     prev_mids=self._prev[4])
        return d

    def load_state_dict(self, d: dict[str, np.ndarray]) -> None:
        if np.asarray(d["tris"]).shape != self.tris.shape or np.any(np.asarray(d["tris"]) != self.tris):
            raise ValueError("state_dict: mesh connectivity differs (mesh_frequency must match)")
        self.t = float(d["t"])
        self.step_count = int(d["step_count"])
        self.nodes = np.array(d["nodes"], float)
        self.phi = np.array(d["phi"], float)
        self.V0 = float(d["V0"])
        self._jet_gap = float(d.get("jet_gap", np.inf))
        self._prev = None
        if "prev_t" in d:
            x0 = np.array(d["prev_nodes"])
            m0 = np.array(d["prev_mids"]) if "prev_mids" in d else self._geometry(x0)[4]
            self._prev = (float(d["prev_t"]), x0, np.array(d["prev_phi"]), np.array(d["prev_q"]), m0)
        self._ev = self._evaluate(self.nodes, self.phi, self.t)


def blasius_flow(edge_velocity: float, thickness: float) -> FlowFn:
    """V_bas(x) = f(z) e_x with the Blasius layer of gpucav.bem.shear (f = 0.99 U_e at z = thickness)."""
    def flow(x: np.ndarray) -> np.ndarray:
        out = np.zeros_like(x)
        out[:, 0] = blasius_velocity(x[:, 2], edge_velocity, thickness)
        return out

    return flow
