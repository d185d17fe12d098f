"""The coating's Module adapter: what the coupling loop drives (docs/CONTRIBUTING-modules.md).

``make_module(case, device)`` returns a :class:`CoatingModule` wrapping the
solver ``solver.CoatingMPM`` (one code for plane strain, r-z and 3D; Taichi
kernels in ``gpucav.kernels.coating.mpm``).  It reads the fluid's wall pressure as a
:class:`gpucav.contracts.WallLoad` and hands the surface velocity back.
"""
from __future__ import annotations

import math

import numpy as np

from ..contracts import WallLoad
from .options import Bottom, CoatingConfig, Coupling, Geometry, LoadSource
from .plots import plot_fields, plot_pit_history, plot_profile, plot_residual_profile
from .solver import CoatingMPM


class CoatingModule:
    """Adapter between the coupling loop and CoatingMPM."""

    name = "coating"

    def __init__(self, case, device):
        self.case = case
        self.cfg: CoatingConfig = case.coating
        self.mpm = CoatingMPM(self.cfg, device, precision=case.precision.value)
        self.axisym = self.cfg.geometry == Geometry.AXISYMMETRIC
        per = "/m" if self.cfg.geometry == Geometry.PLANAR else ""
        self.units = {
            "pit_depth": "m", "p_centre": "Pa", "surface_velocity_centre": "m/s",
            "max_plastic_strain": "1", "max_von_mises": "Pa", "max_temperature": "K",
            "removed_mass": "kg" + per, "removed_volume": "m^3" + per, "mpm_substeps": "1",
        }
        self._coords: np.ndarray | None = None
        self._p_centre = 0.0
        self._initial_top = self.mpm.top_surface()
        # on the spring-dashpot bed the surface has a rest position: the permanent pit is the dip of the
        # centre below a reference ring, sampled as 'pit_relative' and reported at the end
        self.kelvin = self.cfg.bottom == Bottom.KELVIN
        if self.kelvin:
            self.units["pit_relative"] = "m"
        # a body thrown at a rigid wall (Taylor test): track its shape and energy budget
        self.impact = self.cfg.bottom == Bottom.CONTACT or any(v != 0.0 for v in self.cfg.initial_velocity)
        if self.impact:
            self.units.update(body_length="m", body_half_width="m", kinetic_energy="J" + per,
                              plastic_work="J" + per)
            self._total = self.mpm.total_factor  # per radian -> whole body in r-z, quarter -> whole in 3D
            self._ke0 = self._total * self.mpm.energies()[0]
            self._shape0 = self.mpm.body_shape()

    #: the reference ring of the permanent pit: top particles starting at REF_RING[0..1] x width
    REF_RING = (0.7, 0.8)

    def residual_profile(self) -> tuple[np.ndarray, np.ndarray]:
        """Initial radius r0 of the top particles and their dip below the reference ring [m]
        (u_z(ring) - u_z(r0); > 0: below the ring), sorted by r0 (r = x in plane strain, the
        radius in 3D)."""
        top0, top = self._initial_top, self.mpm.top_surface()
        r0, uz = top0[:, 0], top[:, 1] - top0[:, 1]
        w = self.mpm.width
        ring = (r0 >= self.REF_RING[0] * w) & (r0 <= self.REF_RING[1] * w)
        return r0, float(np.mean(uz[ring])) - uz

    def _plastic_work(self) -> float:
        """Plastic work from the adiabatic heating, W_p = heat / Taylor-Quinney beta [J]."""
        beta = self.mpm.mat.taylor_quinney
        return self._total * self.mpm.heat() / beta if beta > 0 else math.nan

    # ------------------------------------------------------------ coupling
    def max_dt(self, t: float) -> float:
        return math.inf  # sub-cycles internally at its own CFL

    def step(self, t: float, dt: float) -> None:
        self.mpm.advance(t, dt)
        if getattr(self.mpm, "table", None) is not None:
            self._p_centre = self.mpm.table.value(t + dt)
        elif not self.mpm.fluid_load:
            self._p_centre = self.mpm.synthetic_scale(t + dt)

    def apply_wall_pressure(self, load: WallLoad) -> None:
        """Use the fluid's wall-pressure map (gpucav.contracts.WallLoad) as top traction.

        coords[0] is r (axisymmetric) or x (planar) measured from the load axis, the
        coating's x = 0; pressure minus load.reference_pressure pushes on the
        deformed top surface until the next call (held over the sub-steps).
        """
        if self.cfg.load.source != LoadSource.FLUID:
            return  # the case asked for the synthetic pulse: the fluid's map is not applied
        want = self.cfg.geometry.value
        if load.geometry != want:
            raise ValueError(f"coating: wall load geometry '{load.geometry}' does not match the coating's '{want}'")
        p3 = np.asarray(load.pressure, float) - self.cfg.load.reference_pressure
        if load.geometry == "3d":
            self.mpm.set_pressure_map(load.coords[0], load.coords[1], p3)
            self._coords = tuple(np.asarray(c, float) for c in load.coords)
            self._p_centre = float(self.mpm.pmap.to_numpy()[0, 0])
            return
        r = np.asarray(load.coords[0], float)
        p = np.asarray(load.pressure, float).reshape(-1) - self.cfg.load.reference_pressure
        order = np.argsort(r)
        r, p = r[order], p[order]
        if r[0] < 0.0:  # a planar wall spanning both sides of x = 0: the layer is symmetric, average them
            rr = np.unique(np.abs(r))
            p = 0.5 * (np.interp(rr, r, p) + np.interp(-rr, r, p))
            r = rr
        self.mpm.set_pressure_profile(r, p)
        self._coords = np.asarray(load.coords[0], float)
        self._p_centre = float(np.interp(0.0, r, p))

    def surface_velocity(self) -> np.ndarray | None:
        """Top-surface normal velocity (+ = towards the fluid) [m/s] on the last WallLoad coords.

        None for one-way coupling (the fluid keeps a rigid wall).
        """
        if self.cfg.load.coupling != Coupling.TWO_WAY or self._coords is None:
            return None
        if isinstance(self._coords, tuple):
            return self.mpm.surface_velocity_map(*self._coords)
        top = self.mpm.top_surface()
        order = np.argsort(top[:, 0])
        return np.interp(np.abs(self._coords), top[order, 0], top[order, 3])

    # ------------------------------------------------------------ records
    def sample(self, t: float) -> dict[str, float]:
        f = self.mpm.fields()
        live = (f["state"] & 8) == 0
        mass, vol = self.mpm.removed()
        top = self.mpm.top_surface()
        extra: dict[str, float] = {}
        if self.impact:
            length, half = self.mpm.body_shape()
            extra = {"body_length": length, "body_half_width": half,
                     "kinetic_energy": self._total * self.mpm.energies()[0], "plastic_work": self._plastic_work()}
        if self.kelvin:
            extra["pit_relative"] = float(self.residual_profile()[1][0])
        return {
            **extra,
            "pit_depth": self.mpm.pit_depth(), "p_centre": self._p_centre,
            "surface_velocity_centre": float(top[0, 3]),
            "max_plastic_strain": float(f["ep"][live].max(initial=0.0)),
            "max_von_mises": float(f["vm"][live].max(initial=0.0)),
            "max_temperature": float(f["temp"][live].max(initial=0.0)),
            "removed_mass": mass, "removed_volume": vol, "mpm_substeps": float(self.mpm.substeps),
        }

    def state_dict(self) -> dict[str, np.ndarray]:
        d = self.mpm.state_dict()
        d["p_centre"] = np.array(self._p_centre)
        if isinstance(self._coords, tuple):
            d["coords_x"], d["coords_y"] = self._coords
        elif self._coords is not None:
            d["coords"] = self._coords
        return d

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        self.mpm.load_state_dict(state)
        self._p_centre = float(state.get("p_centre", 0.0))
        self._coords = np.asarray(state["coords"]) if "coords" in state else None
        if "coords_x" in state:
            self._coords = (np.asarray(state["coords_x"]), np.asarray(state["coords_y"]))

    def summary(self, series: dict[str, np.ndarray]) -> dict[str, tuple[float, str]]:
        f = self.mpm.fields()
        live = (f["state"] & 8) == 0
        out: dict[str, tuple[float, str]] = {}
        if "pit_depth" in series and len(series["pit_depth"]):
            out["max_pit_depth"] = (float(np.max(series["pit_depth"])), "m")
        out["final_pit_depth"] = (self.mpm.pit_depth(), "m")
        ep = f["ep"]
        out["max_plastic_strain"] = (float(ep[live].max(initial=0.0)), "1")
        if ep[live].size and ep[live].max() > 0:
            k = np.flatnonzero(live)[np.argmax(ep[live])]
            # height of the peak above the substrate, as a fraction of the layer (0: interface, 1: surface)
            out["max_plastic_strain_height"] = (float(f["x0"][k, -1] / self.mpm.thickness), "1")
        if self.kelvin:
            out.update(self._permanent_pit(series))
        mass, vol = self.mpm.removed()
        out["removed_mass"] = (mass, self.units["removed_mass"])
        out["removed_volume"] = (vol, self.units["removed_volume"])
        if self.impact:
            # Taylor-test measures: final length and mushroom width against the undeformed body, and
            # where the kinetic energy went (plastic work from the heating, elastic energy, motion)
            length, half = self.mpm.body_shape()
            kin, el = (self._total * e for e in self.mpm.energies())
            wp = self._plastic_work()
            out["final_length_ratio"] = (length / self._shape0[0], "1")
            out["foot_diameter_ratio"] = (half / self._shape0[1], "1")
            if self._ke0 > 0:
                out["kinetic_energy_ratio"] = (kin / self._ke0, "1")
                out["plastic_work_ratio"] = (wp / self._ke0, "1")
                out["energy_balance_ratio"] = ((kin + el + wp) / self._ke0, "1")
            out["max_temperature"] = (float(f["temp"][live].max(initial=0.0)), "K")
        out["particles"] = (float(self.mpm.n), "1")
        out["mpm_substeps"] = (float(self.mpm.substeps), "1")
        return out

    def _permanent_pit(self, series: dict[str, np.ndarray]) -> dict[str, tuple[float, str]]:
        """The permanent pit on the Kelvin bed, with the bed's normal stiffness and damping used.

        Two measures of the centre's permanent dip, each with a known bias:

        * residual_dip: the centre's dip below the reference ring (REF_RING), averaged over the last
          10 % of the samples: the pit as a profilometer sees it, but it also holds whatever elastic
          deflection is left at t_end (ringing, a load still applied);
        * plastic_shortening: the plastic shortening of the material fibre through the centre
          (solver.plastic_fibre_shortening), exactly 0 where nothing yielded, but without the
          elastic spring-back of the residual stresses, which lifts a pit after unloading.

        pit_depth = min(max(residual_dip, 0), plastic_shortening) (0 when the centre fibre never
        yielded): the dip that is really there and plastic.  pit_radius: where the fibres' plastic
        shortening falls to half the centre's (0 without a pit).
        """
        sup = self.mpm.support
        out = {"support_stiffness": (sup["k_n"], "Pa/m"), "support_damping": (sup["c_n"], "Pa s/m")}
        r0, short = self.mpm.plastic_fibre_shortening()
        plastic, radius = float(short[0]), 0.0
        if plastic > 0.0:
            below = np.flatnonzero(short < 0.5 * plastic)
            if below.size:
                k = int(below[0])
                radius = float(np.interp(0.5 * plastic, [short[k], short[k - 1]], [r0[k], r0[k - 1]]))
            else:
                radius = float(r0[-1])
        dips = np.asarray(series.get("pit_relative", []), float)
        dips = dips[np.isfinite(dips)]
        dip = float(np.mean(dips[-max(1, len(dips) // 10):])) if dips.size else float(self.residual_profile()[1][0])
        depth = min(max(dip, 0.0), max(plastic, 0.0))
        out.update(pit_depth=(depth, "m"), pit_radius=(radius if depth > 0.0 else 0.0, "m"),
                   residual_dip=(dip, "m"), plastic_shortening=(plastic, "m"))
        return out

    # ------------------------------------------------------------ outputs
    def vtk_datasets(self, t: float) -> dict:
        """Particles as PolyData with plastic strain, von Mises stress, pressure, displacement."""
        import pyvista as pv

        f = self.mpm.fields()
        d = f["x"].shape[1]
        pts = np.zeros((len(f["x"]), 3))
        pts[:, :d] = f["x"]
        cloud = pv.PolyData(pts)
        cloud.point_data["plastic_strain"] = f["ep"]
        cloud.point_data["von_mises"] = f["vm"]
        cloud.point_data["pressure"] = f["pressure"]
        cloud.point_data["temperature"] = f["temp"]
        disp = np.zeros_like(pts)
        disp[:, :d] = f["x"] - f["x0"]
        cloud.point_data["displacement"] = disp
        vel = np.zeros_like(pts)
        vel[:, :d] = f["v"]
        cloud.point_data["velocity"] = vel
        cloud.point_data["failed"] = ((f["state"] & 8) != 0).astype(np.int32)
        return {"coating": cloud}

    def plots(self, out_dir, series: dict[str, np.ndarray]) -> list:
        name = self.case.name
        paths = []
        if "pit_depth" in series and len(series["pit_depth"]) > 1:
            paths.append(plot_pit_history(out_dir / "coating_pit_depth.png", series, title=name))
        f = self.mpm.fields()
        if f["x"].shape[1] == 3:  # 3D: the slice next to the symmetry plane y = 0, drawn as x-z
            keep = f["x0"][:, 1] < self.mpm.hp
            f = {k: (v[keep][:, [0, 2]] if k in ("x", "x0", "v") else v[keep]) for k, v in f.items()}
        paths.append(plot_profile(out_dir / "coating_profile.png", self._initial_top, self.mpm.top_surface(),
                                  self.axisym, title=name))
        if self.kelvin:
            r0, dip = self.residual_profile()
            rf, short = self.mpm.plastic_fibre_shortening()
            paths.append(plot_residual_profile(out_dir / "coating_pit_profile.png", r0, dip, rf, short, self.axisym,
                                               ring=tuple(f * self.mpm.width for f in self.REF_RING), title=name))
        paths.append(plot_fields(out_dir / "coating_fields.png", f, self.axisym, self.mpm.thickness, title=name))
        return paths


def make_module(case, device) -> CoatingModule:
    return CoatingModule(case, device)


__all__ = ["make_module", "CoatingModule"]
