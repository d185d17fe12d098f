"""Rigid particles as a module of the coupling loop (``Case.particles``): make_module(case, device).

Order within a coupled step (simulation.py): the fluid steps with the bodies' forcing at their pose at t;
then ``step`` samples the fluid at t + dt, applies the mean of the hydrodynamic loads at t and t + dt to
the bodies (sub-cycled at the contact time step), and copies the new pose into the forcing table.
``couple(fluid_view)`` (called by build_simulation when the case has a fluid) installs the source hook.
"""
from __future__ import annotations

import math

import numpy as np

from ..contracts import BlowUp
from ..io.plots import figure, save_figure
from .coupling import FluidCoupling
from .flowfield import plane_field, plot_shear, shear_report
from .rigid import ContactParams, EventLog, RigidBodies, mass_properties, pull_off_force, quat_from_rotvec, rotation_angle
from .surface import surface_quadrature


class ParticlesModule:
    """Adapter around RigidBodies (+ FluidCoupling when a fluid is attached)."""

    name = "particles"

    def __init__(self, case, device=None):
        self.case, self.cfg = case, case.particles
        c = self.cfg
        self.geometry = case.fluid.geometry.value if case.fluid is not None else "3d"
        dim = {"1d": 1, "2d_planar": 2, "2d_axisymmetric": 2, "3d": 3}[self.geometry]
        self.wall_axis = dim - 1
        self.shapes = [b.shape.value for b in c.bodies]
        self.sizes = np.array([b.size for b in c.bodies])
        props = [mass_properties(b.shape.value, b.size, b.density, self.geometry) for b in c.bodies]
        n = len(props)
        lin, ang = np.ones((n, 3)), np.ones((n, 3))
        if self.geometry == "2d_planar":
            lin[:, 2], ang[:, :2] = 0.0, 0.0
        elif self.geometry == "2d_axisymmetric":
            lin[:, [0, 2]], ang[:] = 0.0, 0.0
        for i, b in enumerate(c.bodies):
            if b.fixed:
                lin[i], ang[i] = 0.0, 0.0
        ct = c.contact
        pulls = tuple(pull_off_force(ct.adhesion.value, ct.work_of_adhesion,
                                     (0.5 * b.size if b.shape.value == "sphere" else ct.asperity_radius))
                      for b in c.bodies)
        contact = ContactParams(ct.stiffness, ct.damping_ratio, ct.tangential_ratio, ct.mu_s, ct.mu_k, ct.beta,
                                pulls, ct.dt_factor) if c.wall else None
        g = c.gravity if c.gravity is not None else tuple(-9.81 * (a == self.wall_axis) for a in range(3))
        self.bodies = RigidBodies(props, [b.position for b in c.bodies], [b.velocity for b in c.bodies],
                                  quat_from_rotvec(np.array([b.rotation for b in c.bodies])),
                                  [b.angular_velocity for b in c.bodies], contact=contact, wall_axis=self.wall_axis,
                                  wall_position=c.wall_position, gravity=g, lin_mask=lin, ang_mask=ang)
        self.gap0 = self.bodies.lowest_gap()
        self.all_fixed = all(b.fixed for b in c.bodies)
        self.events = EventLog(self.sizes, c.detach_height, c.detach_duration)
        self.toward = np.asarray(c.toward, dtype=float) / np.linalg.norm(c.toward)
        self.F = np.zeros((n, 3))
        self.M = np.zeros((n, 3))
        self.coupling: FluidCoupling | None = None
        self.units = {}
        for b in range(n):
            p = self._prefix(b)
            self.units.update({f"{p}x": "m", f"{p}y": "m", f"{p}z": "m", f"{p}vx": "m/s", f"{p}vy": "m/s",
                               f"{p}vz": "m/s", f"{p}rotation": "rad", f"{p}gap": "m", f"{p}Fx": "N", f"{p}Fy": "N",
                               f"{p}Fz": "N", f"{p}Mx": "N m", f"{p}My": "N m", f"{p}Mz": "N m", f"{p}contacts": "1",
                               f"{p}sliding": "1", f"{p}qw": "1", f"{p}qx": "1", f"{p}qy": "1", f"{p}qz": "1",
                               f"{p}Fx_pen": "N", f"{p}Fy_pen": "N", f"{p}Fz_pen": "N", f"{p}Mx_pen": "N m",
                               f"{p}My_pen": "N m", f"{p}Mz_pen": "N m"})
        self.shear_rate = math.nan

    def _prefix(self, b: int) -> str:
        return "particle_" if len(self.cfg.bodies) == 1 else f"particle{b}_"

    # ------------------------------------------------------------------ coupling
    def couple(self, fluid) -> None:
        """Attach to a contracts.FluidView (the fluid solver) and install the Brinkman source hook."""
        case = self.case
        eta = self.cfg.coupling.penalty_time
        if eta is None:
            eta = float(fluid.max_dt(case.time.cfl))
        mats = case.fluid.materials
        surfaces = [surface_quadrature(s, float(a), self.geometry, self.cfg.coupling.quadrature)
                    for s, a in zip(self.shapes, self.sizes)]
        self.coupling = FluidCoupling(fluid, surfaces, self.shapes, geometry=self.geometry, penalty_time=eta,
                                      probe_offset=self.cfg.coupling.probe_offset,
                                      viscosities=[m.viscosity for m in mats],
                                      viscous=bool(case.fluid.viscous and self.cfg.coupling.viscous_traction),
                                      wall_axis=self.wall_axis,
                                      wall_position=self.cfg.wall_position if self.cfg.wall else None,
                                      mirrors=self._mirrors(fluid), ramp_time=self.cfg.coupling.ramp_time,
                                      inset=self.cfg.coupling.inset)
        self.coupling.update_bodies(self.bodies)
        self.coupling.install()
        self.F, self.M = self._loads(0.0)
        if self.cfg.report.value == "shear":
            top = f"{'xyz'[self.wall_axis]}_hi"
            sw = next(w for w in case.fluid.boundaries.sliding_walls if w.side == top)
            gap = float(fluid.grid.faces[self.wall_axis][-1]) - self.cfg.wall_position
            self.shear_rate = float(sw.velocity[0]) / gap  # undisturbed Couette flow u = G (z - wall)

    def _loads(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Hydrodynamic force and moment about G (n, 3) each at time t, by the configured measure (coupling.load)."""
        if self.cfg.coupling.load.value == "penalty":
            return self.coupling.penalty_loads(self.bodies, t)
        return self.coupling.forces(self.bodies)

    def _mirrors(self, fluid) -> tuple[tuple[int, float, int], ...]:
        """(axis, coordinate, side) of every 'symmetry' side of the fluid grid."""
        b = self.case.fluid.boundaries
        out = []
        for a in range(fluid.grid.dim):
            for side, name in enumerate((f"{'xyz'[a]}_lo", f"{'xyz'[a]}_hi")):
                if getattr(b, name).value == "symmetry":
                    f = fluid.grid.faces[a]
                    out.append((a, float(f[-1] if side else f[0]), side))
        return tuple(out)

    # ------------------------------------------------------------------ loop
    def max_dt(self, t: float) -> float:
        """The penalty's stability cap when coupled (the contact step is sub-cycled): dt <= eta; with viscosity
        also dt / eta <= 1.8 - 2 CFL, because the fluid's explicit diffusion already uses 2 CFL of the SSP-RK
        real-axis stability interval [-2, 0] (nu dt / h^2 <= CFL / (2 D)) and the penalty adds dt / eta (a 3D
        viscous run at CFL 0.8 with dt = eta blew up)."""
        if self.coupling is None:
            return math.inf
        eta = self.coupling.eta
        if self.coupling.viscous_fluid:
            eta *= min(1.0, max(0.1, 1.8 - 2.0 * float(self.case.time.cfl)))
        return eta

    def step(self, t: float, dt: float) -> None:
        rb = self.bodies
        if self.all_fixed:  # held bodies never move: their loads are measured when sampled (sample())
            return
        if self.coupling is not None:
            F1, M1 = self._loads(t + dt)
            F, M = 0.5 * (self.F + F1), 0.5 * (self.M + M1)
            self.F, self.M = F1, M1
        else:
            F = M = None
        rb.advance(dt, F, M)
        if not (np.all(np.isfinite(rb.x)) and np.all(np.isfinite(rb.q))):
            raise BlowUp("particles", -1, t + dt, "body state", "non-finite position or orientation")
        if self.coupling is not None:
            self.coupling.update_bodies(rb)
        self.events.update(t + dt, rb)

    def sample(self, t: float) -> dict[str, float]:
        rb = self.bodies
        if self.all_fixed and self.coupling is not None:
            self.F, self.M = self._loads(t)
        ang = rotation_angle(rb.q, rb.q0)
        gap = rb.lowest_gap()
        out: dict[str, float] = {}
        for b in range(rb.n):
            p = self._prefix(b)
            for a, nm in enumerate("xyz"):
                out[f"{p}{nm}"] = float(rb.x[b, a])
                out[f"{p}v{nm}"] = float(rb.v[b, a])
                out[f"{p}F{nm}"] = float(self.F[b, a])
                out[f"{p}M{nm}"] = float(self.M[b, a])
            for a, nm in enumerate("wxyz"):
                out[f"{p}q{nm}"] = float(rb.q[b, a])
            out.update({f"{p}rotation": float(ang[b]), f"{p}gap": float(gap[b]), f"{p}contacts": float(rb.contacts[b]),
                        f"{p}sliding": float(rb.sliding[b])})
        if self.coupling is not None:  # the second load measure (Brinkman reaction), for comparison
            Fp, Mp = self.coupling.penalty_loads(rb, t)
            for b in range(rb.n):
                p = self._prefix(b)
                for a, nm in enumerate("xyz"):
                    out[f"{p}F{nm}_pen"], out[f"{p}M{nm}_pen"] = float(Fp[b, a]), float(Mp[b, a])
        return out

    def state_dict(self) -> dict[str, np.ndarray]:
        d = {f"body/{k}": v for k, v in self.bodies.state_dict().items()}
        d.update({f"events/{k}": v for k, v in self.events.state_dict().items()})
        d.update({"F": self.F.copy(), "M": self.M.copy()})
        return d

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        self.bodies.load_state_dict({k[5:]: v for k, v in state.items() if k.startswith("body/")})
        self.events.load_state_dict({k[7:]: v for k, v in state.items() if k.startswith("events/")})
        self.F, self.M = np.asarray(state["F"], dtype=float), np.asarray(state["M"], dtype=float)
        if self.coupling is not None:
            self.coupling.update_bodies(self.bodies)

    def summary(self, series: dict[str, np.ndarray]) -> dict[str, tuple[float, str]]:
        """Body 0's particle_dx, particle_dz_max, particle_rotation, detached, detach_time (+ event times)."""
        rb, ev = self.bodies, self.events
        out: dict[str, tuple[float, str]] = {}
        for b in range(rb.n):
            p = "particle_" if b == 0 else f"particle{b}_"
            dz = max(0.0, float(ev.dz_max[b] - self.gap0[b]))
            out.update({f"{p}dx": (float((rb.x[b] - rb.x0[b]) @ self.toward), "m"), f"{p}dz_max": (dz, "m"),
                        f"{p}rotation": (float(rotation_angle(rb.q, rb.q0)[b]), "rad"),
                        f"{p.rstrip('_')}_detached" if b else "detached": (float(not math.isnan(ev.t_detach[b])), "1"),
                        f"{p.rstrip('_')}_detach_time" if b else "detach_time": (float(ev.t_detach[b]), "s"),
                        f"{p}slide_time": (float(ev.t_slide[b]), "s"), f"{p}roll_time": (float(ev.t_roll[b]), "s"),
                        f"{p}lift_time": (float(ev.t_lift[b]), "s")})
        if self.coupling is not None and self.cfg.report.value == "shear":
            out.update(self._shear_summary())
        return out

    def _shear_summary(self) -> dict[str, tuple[float, str]]:
        """Fig. 17 items (gpucav/particles/flowfield.py) and body 0's loads from both measures, with the
        drag and lift over mu G a^2 and the moment over mu G a^3 (a the body size)."""
        rb, wa = self.bodies, self.wall_axis
        X = rb.x[0]
        f = plane_field(self.coupling.fluid, float(X[1]))
        out = shear_report(f, float(X[0]), float(X[wa]), self.cfg.wall_position, 0.5 * float(self.sizes[0]),
                           self.shear_rate)
        mu = self.coupling.viscosity_of_liquid
        a = float(self.sizes[0])
        # tumbling moment: positive turns the top of the body downstream (3D: +y; planar: -z)
        sign, axis = (1.0, 1) if self.geometry == "3d" else (-1.0, 2)
        Fp, Mp = self.coupling.penalty_loads(rb)
        F, M = self.coupling.forces(rb)
        scale = mu * self.shear_rate * a * a
        out["shear_rate"] = (self.shear_rate, "1/s")
        for tag, (FF, MM) in (("", (F, M)), ("_penalty", (Fp, Mp))):
            out[f"particle_drag{tag}"] = (float(FF[0, 0]), "N")
            out[f"particle_lift{tag}"] = (float(FF[0, wa]), "N")
            out[f"particle_tumble_moment{tag}"] = (sign * float(MM[0, axis]), "N m")
            out[f"particle_drag_coefficient{tag}"] = (float(FF[0, 0]) / scale, "1")
            out[f"particle_lift_coefficient{tag}"] = (float(FF[0, wa]) / scale, "1")
            out[f"particle_moment_coefficient{tag}"] = (sign * float(MM[0, axis]) / (scale * a), "1")
        return out

    # ------------------------------------------------------------------ outputs
    def vtk_datasets(self, t: float) -> dict:
        import pyvista as pv  # optional heavy dependency (VTK output only)

        rb = self.bodies
        R = rb.rotation()
        meshes = []
        for b in range(rb.n):
            a = float(self.sizes[b])
            m = pv.Cube(x_length=a, y_length=a, z_length=a) if self.shapes[b] == "cube" else pv.Sphere(radius=a / 2)
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = R[b], rb.x[b]
            m = m.transform(T, inplace=False)
            m.point_data["body"] = np.full(m.n_points, b)
            meshes.append(m)
        out = meshes[0]
        for m in meshes[1:]:
            out = out.merge(m)
        return {"particles": out}

    def plots(self, out_dir, series):
        """Figs. 21/23/24/26: centre displacement along the bubble line and lift vs time (with R_eq if any)."""
        t = series.get("t")
        if t is None or len(t) < 2:
            return []
        fig, (ax1, ax2) = figure(1, 2, figsize=(10, 4))
        for b in range(self.bodies.n):
            p = self._prefix(b)
            x = np.stack([series[f"{p}{c}"] for c in "xyz"], axis=1)
            dx = (x - self.bodies.x0[b]) @ self.toward
            ax1.plot(t * 1e6, dx * 1e6, label=f"body {b}: dx")
            ax2.plot(t * 1e6, (x[:, self.wall_axis] - self.bodies.x0[b, self.wall_axis]) * 1e6, label=f"body {b}")
        ax1.set_xlabel("t [us]"), ax1.set_ylabel("centre displacement away from bubble [um]")
        ax2.set_xlabel("t [us]"), ax2.set_ylabel("centre lift [um]")
        if "fluid_R_eq" in series:
            tw = ax1.twinx()
            tw.plot(t * 1e6, series["fluid_R_eq"] * 1e6, "k--", lw=0.8)
            tw.set_ylabel("bubble R_eq [um]")
        ax1.legend(), ax1.set_title(self.case.name)
        fig.tight_layout()
        paths = [save_figure(fig, out_dir / "particle_trajectory.png")]
        if self.coupling is not None and self.cfg.report.value == "shear":
            X = self.bodies.x[0]
            f = plane_field(self.coupling.fluid, float(X[1]))
            paths.append(plot_shear(out_dir, f, float(X[0]), float(X[self.wall_axis]), self.cfg.wall_position,
                                    0.5 * float(self.sizes[0]), self.shear_rate, self.case.name))
        return paths


def make_module(case, device=None) -> ParticlesModule:
    """The bodies live on the host; the coupling kernels run on the fluid's device (see couple())."""
    return ParticlesModule(case, device)


__all__ = ["ParticlesModule", "make_module"]
