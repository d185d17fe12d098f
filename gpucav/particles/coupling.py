"""Two-way link between rigid bodies and the compressible fluid, through contracts.FluidView / SourceHook.

Body -> fluid: direct forcing by Brinkman volume penalisation (Angot, Bruneau & Fabrie 1999), a source in
the fluid's right-hand side every Runge-Kutta stage (kernels/particles: add_body_forcing),
f = -chi rho (u - u_b) / eta on the momentum and f . u on the energy, chi the solid fraction of the cell
from the body's signed distance.  The fluid kernels are untouched and every material stays in the cell, so
a cell holding gas, liquid and solid together (the bubble a few um from the cube) needs no special case:
the solid fraction only drives that cell's shared velocity toward the body's.  Stability: the source
is stiff with rate 1/eta; SSP-RK2/RK3 are stable for dt / eta <= 2 (2.51), and the module caps the coupled
step at eta (dt / eta <= 1, no overshoot), eta defaulting to the fluid's first CFL step.  With no body
the hook is not installed (``fluid.source`` stays None) and the fluid's path is unchanged.

Fluid -> body: the wetted-surface traction (pressure and, with a viscous fluid, viscous stress) sampled
by kernels/particles: sample_probes at probe points outside the smeared surface, integrated on the host
(gpucav/particles/surface.py).  A probe beyond a symmetry plane of the grid (``mirrors``) samples its mirror
point inside, with the velocity gradient reflected (M G M, M the reflection), so a body cut by the plane
(the cube on y = 0 of the half-domain cases) gets its whole surface traction.  ``penalty_loads`` is the
second measure of the same load: the reaction of the Brinkman forcing summed over the cells (exact in a
steady state, whatever the surface probes see), with the mirrored half added for a body centred on a
symmetry plane.  This file knows no Case.

Where the forced body's surface sits (``inset``): chi = clamp(1/2 - d/h - inset, 0, 1) reaches 0 at d = (1/2 -
inset) h.  The penalty rate chi / eta is ~15 chi times the viscous rate nu / h^2 at the default eta (the first
viscous CFL-0.4 step, nu eta / h^2 = 1/15), so nearly every cell with chi > 0 is held at the body's velocity:
in an inertial flow the rigid region is about the union of those cells, which inset 1/2 makes the nominal
body (accelerating liquid 1 + C_m = 1.454 vs 1.5 at 6 cells per radius; inset -0.26: 1.727), but the
no-slip surface of a viscous flow sits at the centres of the outermost forced cells (the velocity is
cell-centred) plus a penetration ~ sqrt(nu eta): a flat Brinkman wall in plane Couette flow at the
default eta puts it 0.76 h inside the nominal surface with inset 1/2, averaged over the surface's
position in its cell (0.54 to 1.09 h; tests/test_particles_brinkman_wall.py).  INSET_VISCOUS = -0.26
puts it on the nominal surface (mean -0.007 h, -0.22 to +0.23 h): use it where the viscous load matters (Stokes flow,
O'Neill's sphere); INSET_INERTIAL = 1/2 (the default) where the added mass and pressure load do.  The depth
is h/2 plus the penetration ~ sqrt(nu eta): 0.761 h at nu eta / h^2 = 1/15, 0.624 h at 1/60 (eta / 4), i.e.
depth ~ 0.49 h + 1.06 sqrt(nu eta); INSET_VISCOUS = -0.26 = -sqrt(1/15) holds for the default eta only (an
acoustically limited step, nu eta / h^2 << 1/15, wants an inset nearer 0: -sqrt(nu eta) / h).
"""
from __future__ import annotations

import math

import numpy as np
import warp as wp

from ..contracts import FluidView
from ..kernels.launch import LaunchCache
from ..kernels.particles import BODY_COLUMNS, kernels_for
from .rigid import RigidBodies
from .surface import Surface, integrate, probe_plan

INSET_INERTIAL = 0.5  # chi's ramp inset for inertial loads: the forced cells' volume = the nominal body's
# for viscous loads: the flat-wall no-slip surface on the nominal one at eta = the viscous CFL-0.4 step
# (measured mean offset 0.761 h inside with inset 0.5, tests/test_particles_brinkman_wall.py: 0.5 - 0.76)
INSET_VISCOUS = -0.26


class FluidCoupling:
    """Forces on the bodies from a FluidView and the bodies' forcing of it (installed as its source hook)."""

    def __init__(self, fluid: FluidView, surfaces: list[Surface], shapes: list[str], *, geometry: str,
                 penalty_time: float, probe_offset: float = 1.0, viscosities=None, viscous: bool = False,
                 wall_axis: int = 1, wall_position: float | None = 0.0,
                 mirrors: tuple[tuple[int, float, int], ...] = (), ramp_time: float = 0.0,
                 inset: float = INSET_INERTIAL):
        self.fluid = fluid
        self.surfaces = surfaces
        self.shapes = shapes
        self.geometry = geometry
        self.eta = float(penalty_time)
        self.k = kernels_for(fluid.real)
        g = fluid.grid
        self.dim = g.dim
        dev, real = fluid.device, fluid.real
        self.np_real = np.float64 if real == wp.float64 else np.float32
        self.centres_np = [0.5 * (g.padded_faces[a][1:] + g.padded_faces[a][:-1]) for a in range(3)]
        self.centres = [wp.array(c.astype(self.np_real), dtype=real, device=dev) for c in self.centres_np]
        visc = np.zeros(fluid.nmat) if viscosities is None else np.asarray(viscosities, dtype=float)
        self.visc = wp.array(visc.astype(self.np_real), dtype=real, device=dev)
        self.viscous = bool(viscous) and bool(np.any(visc > 0))
        self.viscous_fluid = bool(getattr(fluid, "viscous", False))  # the fluid's explicit diffusion is on
        self.viscosity_of_liquid = float(visc[0])  # material 0 [Pa s]
        self.wall_axis, self.wall = wall_axis, wall_position
        fa = g.faces[wall_axis]
        self.h_wall = float(fa[1] - fa[0])
        self.offset = probe_offset
        # chi ramps from 0 at (1/2 - inset) h outside the surface to 1 one cell further in (inset 1/2: from the
        # surface; accelerating liquid 1.454 vs 1.5 rho V a; 0: 1.61); see the module note and INSET_VISCOUS
        self.inset = float(inset)
        self.table = wp.zeros((len(surfaces), BODY_COLUMNS), dtype=real, device=dev)
        self.previous = fluid.source
        # symmetry planes (axis, coordinate, side: 0 low = the domain is above it, 1 high = below)
        self.mirrors = tuple((int(a), float(c), int(s)) for a, c, s in mirrors)
        self.faces = [wp.array(g.padded_faces[a].astype(self.np_real), dtype=real, device=dev) for a in range(3)]
        self.axisymmetric = geometry == "2d_axisymmetric"
        self.ramp_time = float(ramp_time)
        self._buffers = None  # sample()'s device arrays (_probe_buffers)
        #: the recorded forcing and probe launches (kernels/launch.py; GPUCAV_RECORDED_LAUNCHES=0: plain wp.launch)
        self.launches = LaunchCache()

    # ------------------------------------------------------------------ body -> fluid
    def strength(self, t: float) -> float:
        """Forcing ramp factor at time t: sin^2(pi t / (2 ramp_time)) until ramp_time, then 1."""
        if self.ramp_time <= 0.0 or t >= self.ramp_time:
            return 1.0
        return math.sin(0.5 * math.pi * max(t, 0.0) / self.ramp_time) ** 2

    def install(self) -> None:
        self.fluid.source = self.source

    def source(self, fluid, q, w, t, rhs) -> None:
        """contracts.SourceHook: add the bodies' Brinkman forcing (and any hook installed before)."""
        if self.previous is not None:
            self.previous(fluid, q, w, t, rhs)
        g = fluid.grid
        self.launches.launch("add_body_forcing", self.k.add_body_forcing, g.interior_shape, device=fluid.device,
                             inputs=[w, fluid.nmat, fluid.dim, *self.centres, *g.halos, self.table,
                                     len(self.surfaces), fluid.real(self.strength(t) / self.eta),
                                     fluid.real(self.inset)],
                             outputs=[rhs])

    def update_bodies(self, rb: RigidBodies) -> None:
        """Copy the bodies' pose and velocity into the device table the forcing kernel reads."""
        R = rb.rotation()
        w = rb.omega()
        tab = np.zeros((rb.n, BODY_COLUMNS))
        for b in range(rb.n):
            tab[b, 0:3], tab[b, 3:6], tab[b, 6:9] = rb.x[b], rb.v[b], w[b]
            tab[b, 9:18] = R[b].reshape(-1)
            s = self.surfaces[b]
            if self.shapes[b] == "cube":
                tab[b, 18], tab[b, 19:22] = 0.0, s.half
            else:
                tab[b, 18], tab[b, 19:22] = 1.0, s.half
            if self.geometry == "2d_planar":
                tab[b, 21] = 1e30
                tab[b, 2] = 0.0
        self.table.assign(tab.astype(self.np_real))

    # ------------------------------------------------------------------ fluid -> body
    def cell_size(self, X: np.ndarray) -> float:
        """Largest grid spacing at the point X [m]."""
        h = 0.0
        for a in range(self.dim):
            f = self.fluid.grid.faces[a]
            i = int(np.clip(np.searchsorted(f, X[a]) - 1, 0, len(f) - 2))
            h = max(h, float(f[i + 1] - f[i]))
        return h

    def sample(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p (K,), mu (K,), grad u (K, 3, 3)) of the fluid at points (K, 3) [Pa, Pa s, 1/s]."""
        fl = self.fluid
        dev = fl.device
        K = len(points)
        points = np.array(points, dtype=float)
        flip = np.ones((K, 3))
        for a, c, side in self.mirrors:
            out = points[:, a] > c if side else points[:, a] < c
            points[out, a] = 2.0 * c - points[out, a]
            flip[out, a] = -1.0
        pts, p, mu, grad = self._probe_buffers(K)
        pts.assign(points.astype(self.np_real))
        n0, n1, n2 = (len(c) for c in self.centres_np)
        self.launches.launch("sample_probes", self.k.sample_probes, K, device=dev,
                             inputs=[fl.w, self.visc, fl.nmat, fl.dim, *self.centres, n0, n1, n2, pts],
                             outputs=[p, mu, grad])
        G = grad.numpy().astype(float).reshape(K, 3, 3)
        if self.mirrors:  # du_c/dx_b at the mirror point of a reflected probe: M G M
            G = G * flip[:, :, None] * flip[:, None, :]
        return p.numpy().astype(float), mu.numpy().astype(float), G

    def _probe_buffers(self, K: int) -> tuple:
        """The device arrays of sample() for K probes (points, p, mu, grad), kept while K stays the same (it
        changes only when a face's film points change); sample_probes writes every output element, and sample()
        copies what it reads back, so reusing them changes nothing."""
        if self._buffers is None or self._buffers[0].shape[0] != K:
            dev, real = self.fluid.device, self.fluid.real
            self._buffers = (wp.zeros((K, 3), dtype=real, device=dev), wp.zeros(K, dtype=real, device=dev),
                             wp.zeros(K, dtype=real, device=dev), wp.zeros((K, 9), dtype=real, device=dev))
        return self._buffers

    def forces(self, rb: RigidBodies) -> tuple[np.ndarray, np.ndarray]:
        """Hydrodynamic force and moment about G of every body (n, 3) each, from the current fluid state."""
        R = rb.rotation()
        plans = []
        for b, s in enumerate(self.surfaces):
            d = self.offset * self.cell_size(rb.x[b])
            plans.append(probe_plan(s, rb.x[b], R[b], d, geometry=self.geometry, wall_axis=self.wall_axis,
                                    wall=self.wall, h_wall=self.h_wall))
        sizes = [len(pl.probes) for pl in plans]
        p, mu, grad = self.sample(np.concatenate([pl.probes for pl in plans]))
        F = np.zeros((rb.n, 3))
        M = np.zeros((rb.n, 3))
        start = 0
        for b, pl in enumerate(plans):
            sl = slice(start, start + sizes[b])
            start += sizes[b]
            F[b], M[b] = integrate(pl, self.surfaces[b], rb.x[b], p[sl], mu[sl] if self.viscous else None,
                                   grad[sl] if self.viscous else None, geometry=self.geometry)
        return F, M

    def penalty_loads(self, rb: RigidBodies, t: float = math.inf) -> tuple[np.ndarray, np.ndarray]:
        """Reaction of the Brinkman forcing on every body (n, 3) force and (n, 3) moment about G, from the
        current fluid state and the device body table (kernels/particles: penalty_loads); planar: per the
        body's depth like forces(); r-z: the axial force only; a body centred on a mirror plane gets the
        mirror image of its in-domain half added; ``t`` [s]: the time of the fluid state (the forcing's ramp)."""
        fl = self.fluid
        g = fl.grid
        loads = wp.zeros((len(self.surfaces), 6), dtype=fl.real, device=fl.device)
        wp.launch(self.k.penalty_loads, dim=g.interior_shape, device=fl.device,
                  inputs=[fl.w, fl.nmat, fl.dim, 1 if self.axisymmetric else 0, *self.centres, *self.faces,
                          *g.halos, self.table, len(self.surfaces), fl.real(self.strength(t) / self.eta),
                          fl.real(self.inset)],
                  outputs=[loads])
        L = loads.numpy().astype(float)
        F, M = L[:, :3].copy(), L[:, 3:].copy()
        for a, c, _side in self.mirrors:
            for b in range(rb.n):
                if abs(rb.x[b, a] - c) <= 1e-9 * max(float(self.surfaces[b].half), 1e-30):
                    R = np.ones(3)
                    R[a] = -1.0
                    F[b] = F[b] + R * F[b]
                    M[b] = M[b] - R * M[b]  # a moment is a pseudo-vector: det(M) M m
        if self.geometry == "2d_planar":
            depth = np.array([2.0 * s.half for s in self.surfaces])
            F, M = F * depth[:, None], M * depth[:, None]
            F[:, 2], M[:, :2] = 0.0, 0.0
        elif self.axisymmetric:
            F[:, [0, 2]], M[:] = 0.0, 0.0
        return F, M


__all__ = ["FluidCoupling", "INSET_INERTIAL", "INSET_VISCOUS"]
