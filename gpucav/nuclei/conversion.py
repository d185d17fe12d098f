"""A nucleus that outgrows the grid becomes a resolved gas pocket of the fluid, and back (``nuclei.conversion``).

Runs after the nuclei's deposit in every coupled step (NucleiModule.deposit).  The device flags the nuclei to
convert (kernels/nuclei/conversion.py); each conversion works on a host copy of a box of the fluid around the
bubble (box math in gpucav/nuclei/pockets.py) and writes the box back.

Up (nucleus -> pocket), for an active nucleus with dR/dt > 0 and R > up_radius dx_ref or a sampled
neighbourhood void fraction above up_void_fraction:

* gas: a sphere of the nucleus' volume at its position (cut cells sub-sampled, the fractions normalised so that
  sum(beta V_cell) = share V to round-off); the gas material gets density m / V and energy density
  rho e(m / V, p_g), p_g = p_g0 (R0 / R)^(3k): the nucleus' gas mass m = p_g0 V0 / (R_gas T) (or the mass it
  came back with) and its gas energy p_g V / (gamma - 1) are put in to round-off.  Where gas is already there
  (a touching pocket, void fraction near 1) the sphere takes only the liquid's room and grows until it holds
  its volume: it joins that pocket instead of compressing it.
* liquid: the cells' liquid shrinks to the room the gas leaves; its pressure and velocity get the difference
  between the sharp potential flow of a sphere of radius R, rate R' and acceleration R'' and the
  Gaussian-smoothed flow the two-way coupling had put there (pockets.near_field_difference), summed over the
  images in walls and symmetry planes; density follows the pressure change along the isentrope (dp / c^2);
  then one factor lambda on the liquid densities of the box makes the liquid mass
  sum (1 - alpha_nuclei) (alpha rho)_liquid V over the box what it was (the nucleus' own void leaves the
  nuclei field, the sphere enters the volume fractions), and the energies are set at the target pressures.
* the nucleus slot goes inactive; the pocket is tracked (its nucleus id, slot, share, centre, box).

Kinetic energy: the box then holds the cell-centre values of the sharp flow; the summary gives the box's liquid
kinetic energy before / after against the exact 2 pi rho R^3 R'^2 (share of it) of an unbounded liquid
(``ke_fraction_before`` / ``ke_fraction_after``).  Not represented: the part of the 1/r^4 energy density inside
the cells next to the wall (a cell average cannot hold it: ~R/(R + dx) of the total sits within one cell of a
bubble of radius R), the flow beyond the box (the grid keeps its own), and the gas' kinetic energy (zero).

Down (pocket -> nucleus), for a tracked pocket whose volume shrinks (dV/dt < 0 from its last three checks)
below down_radius dx_ref (equivalent radius) or which has at most down_cells cells of more than half gas:

* the pocket is the connected set of cells with gas fraction > alpha_cut grown by ``margin`` cells; its gas
  above the floor alpha_min (volume, mass, energy; exact sums) leaves the fluid and becomes the nucleus: R from
  the volume, p_g = (gamma - 1) E / V, p_g0 re-based on the slot's R0, position = gas centroid (on the
  symmetry planes the pocket reaches: then it is shared with its image), velocity = mean velocity of its cells
  (normal components on those planes zero), R' and R'' from the volume history (R'' from a least-squares fit of
  the liquid pressure around it, p = p_inf + B / r, when there are enough liquid cells).
* the liquid fills the gas' volume; the sharp near field is replaced by the smoothed one (the reverse of up),
  inside the former pocket (its region) the smoothed pressure about the fitted p_inf and (``down_velocity``
  'region', default) the pocket's mean velocity plus the smoothed source flow: the mixture of a smeared pocket
  does not move with the homologous R' r / R that 'shifted' takes off there; the same lambda keeps the liquid mass.

Regimes: void fraction near 1 -- nuclei in dense clusters convert on the void-fraction test before the source
form's (1 - alpha) gets small (alpha is clipped at nuclei.alpha_max in the sources anyway), the resolved model
carries gas fractions up to 1; two bubbles touching -- a sphere converting into existing gas joins it (above),
two tracked pockets whose centres come closer than the larger radius merge into one record (the other nucleus
id ends, counted ``pockets_merged``), a nucleus converting across a symmetry plane merges with its image (it moves
onto the plane with twice the volume); next to a wall -- images in the near field, the sphere stays inside
(the nuclei keep >= R from walls), a pocket squashed on a wall goes back with its volume, the nucleus is pushed
R off the wall by the next confinement; next to an open side -- a nucleus whose sphere would cross it stays a
nucleus (``conversions_blocked``); a pocket whose gas reaches an open side is not converted back: its gas
leaves through the far field with the flow and the record is dropped once it holds no gas above alpha_cut
(``pockets_left_domain``, its last gas mass in ``gas_mass_left_domain``).  Every written box is checked: a
non-finite or negative state raises BlowUp (never a silent NaN).
"""
from __future__ import annotations

import json
import logging
import math
from dataclasses import asdict, dataclass, field

import numpy as np
import warp as wp
from scipy import ndimage

from ..contracts import BlowUp
from ..kernels.nuclei.conversion import conversion_kernels_for
from . import conversion_report as report
from . import pockets as pk
from .conversion_options import ConversionConfig, gas_material_index

log = logging.getLogger(__name__)


@dataclass
class Pocket:
    """A tracked resolved gas pocket."""

    ident: int  # nucleus id it came from (-1: found by a scan)
    slot: int  # nucleus slot it goes back to (-1: a new one)
    share: float  # fraction of the whole bubble inside the domain (symmetry planes)
    onplane: int  # bits of the symmetry sides it sits on (nuclei convention)
    center: list  # whole-bubble centre [m]
    R: float  # equivalent radius of the whole bubble [m]
    box_lo: list
    box_hi: list
    hist: list = field(default_factory=list)  # (t, V whole) of the last (up to 5) checks
    mass: float = 0.0  # whole-bubble gas mass at the last check [kg]
    born: float = 0.0  # time of its conversion [s]
    armed: bool = True  # may convert back (False until it has grown past down_radius, if it was born smaller)

    @property
    def box(self) -> pk.Box:
        return pk.Box(tuple(self.box_lo), tuple(self.box_hi))


class Conversion:
    """Nucleus <-> pocket conversions of one NucleiSolver and its fluid (module docstring)."""

    units = {"conversion_pockets": "1", "conversion_gas_mass": "kg"}

    def __init__(self, cfg: ConversionConfig, ncfg, solver, liquid, ginfo, gas: int, *, track: bool = False,
                 probe_cell: tuple[int, int, int] | None = None, reference: dict | None = None):
        self.cfg, self.ncfg, self.solver, self.liquid, self.g = cfg, ncfg, solver, liquid, gas
        self.ginfo = ginfo
        self.dx = np.asarray(ginfo.dx, dtype=float)
        self.dxr = float(np.prod(self.dx) ** (1.0 / 3.0))
        self.track_on = track
        self.probe_cell = probe_cell  # (i, j, k) of fluid probe 0 (tracking: the pressure-spike record)
        self.reference = reference  # R0, pg0, driving, t_end of nucleus 0 for the Keller-Herring comparison
        self.mass: dict[int, float] = {}  # slot -> whole-bubble gas mass [kg] of nuclei that were resolved once
        self.pockets: list[Pocket] = []
        self.counts = {"up": 0, "down": 0, "blocked": 0, "merged": 0, "left": 0, "adopted": 0}
        self.blocked_slots: set[int] = set()
        self.events: list[dict] = []  # one per conversion (kind, t, step, ident, R, errors, ...)
        self.track: list[tuple[float, float, int]] = []  # (t, R_eq, 0 nucleus | 1 pocket) of nucleus id 0
        self.probe: list[tuple[float, float]] = []  # (t, p) at fluid probe 0 every step (tracking)
        self.gas_left = 0.0  # gas mass that left through open sides in pockets [kg]
        self.fluid = None
        self._flag_count = wp.zeros(1, dtype=wp.int32, device=solver.device)
        self._flagged = wp.zeros(max(64, min(solver.capacity, 4096)), dtype=wp.int32, device=solver.device)

    # ------------------------------------------------------------ plumbing
    def bind(self, fluid) -> None:
        """Attach to the fluid adapter (``state`` holds q, ``solver`` the FluidSolver: mats, w, relax)."""
        self.fluid = fluid
        fs = fluid.solver
        self.fs, self.mats, self.N = fs, fs.mats, fs.nmat
        self.kc = conversion_kernels_for(fs.real)
        self.h = tuple(fs.grid.halos)
        self.alpha_min = float(fs.cfg.alpha_min)
        self.liq = [m for m in range(self.N) if m != self.g]
        self.G = self.mats[self.g].G

    def _gather(self, arr, box: pk.Box, v0: int, rows: int, padded: bool = True) -> np.ndarray:
        nk, nj, ni = box.shape
        out = wp.empty((rows, nk, nj, ni), dtype=arr.dtype, device=self.solver.device)
        o = [box.lo[a] + (self.h[a] if padded else 0) for a in range(3)]
        kern = self.kc.gather_box if padded else self.kc.gather_field
        wp.launch(kern, dim=(rows, nk, nj, ni), device=self.solver.device, inputs=[arr, v0, o[0], o[1], o[2]],
                  outputs=[out])
        return out.numpy().astype(np.float64)

    def _scatter(self, qb: np.ndarray, box: pk.Box) -> None:
        src = wp.array(qb.astype(self.fs.np_real), dtype=self.fs.real, device=self.solver.device)
        nk, nj, ni = box.shape
        o = [box.lo[a] + self.h[a] for a in range(3)]
        wp.launch(self.kc.scatter_box, dim=(qb.shape[0], nk, nj, ni), device=self.solver.device,
                  inputs=[src, o[0], o[1], o[2]], outputs=[self.fluid.state.q])

    def _get(self, name: str, b: int):
        return getattr(self.solver, name)[b: b + 1].numpy()[0].copy()

    def _put(self, name: str, b: int, value) -> None:
        arr = getattr(self.solver, name)
        arr[b: b + 1].assign(np.asarray([value], dtype=np.int32 if arr.dtype == wp.int32 else np.float64))

    def gas_mass_of(self, b: int) -> float:
        """Whole-bubble gas mass of nucleus slot b [kg]: p_g0 V0 / (R_gas T), or the mass it came back with."""
        if b in self.mass:
            return self.mass[b]
        R0, pg0 = float(self._get("R0", b)), float(self._get("pg0", b))
        return pg0 * 4.0 / 3.0 * math.pi * R0**3 / (self.cfg.gas_constant * self.cfg.gas_temperature)

    # --------------------------------------------------------------- step
    def after_deposit(self, fluid) -> None:
        """One coupled step's conversions (the loop calls it through NucleiModule.deposit)."""
        if self.fluid is None:
            self.bind(fluid)
        st = fluid.state
        t, step = float(st.t), int(st.step)
        changed = False
        for b in self._flagged_slots():
            changed |= self._convert_up(b, t, step)
        if self.cfg.scan_every and step % self.cfg.scan_every == 0:
            self._scan(t)
        if step % self.cfg.check_every == 0:
            changed |= self._check_pockets(t, step)
        if changed:
            self.fs.relax(st.q)
            self.fs.update_primitives(st.q, t)
        if self.track_on:
            self._record(t)

    def _flagged_slots(self) -> list[int]:
        s = self.solver
        self._flag_count.zero_()
        wp.launch(self.kc.flag_growing_nuclei, dim=s.capacity, device=s.device,
                  inputs=[s.R, s.Rd, s.a_s, s.active, self.cfg.up_radius * self.dxr, self.cfg.up_void_fraction],
                  outputs=[self._flag_count, self._flagged])
        n = int(self._flag_count.numpy()[0])
        if n == 0:
            return []
        if n > self._flagged.shape[0]:
            self._flagged = wp.zeros(2 * n, dtype=wp.int32, device=s.device)
            return self._flagged_slots()
        return sorted(int(b) for b in self._flagged.numpy()[:n] if int(b) not in self.blocked_slots)

    # ------------------------------------------------------------ helpers
    def _sigma(self, R: float, Rd: float) -> tuple[float, float]:
        kw = self.ncfg.kernel_width
        return kw * max(self.dxr, R), (kw * Rd if R > self.dxr else 0.0)

    def _reach(self, R: float, sig: float) -> float:
        return R + 4.0 * sig + float(self.dx.max())

    def _cell_arrays(self, qb: np.ndarray, wb: np.ndarray):
        N = self.N
        return qb[:N], qb[N:2 * N], qb[2 * N:3 * N], wb[2 * N + 3], np.moveaxis(wb[2 * N:2 * N + 3], 0, -1)

    def _rebuild(self, qb, wb, alpha_new, gas_mass, gas_rhoe, p_new, u_new, a_old, a_new, vol) -> tuple[np.ndarray, float]:
        """The box's new conserved state: liquid materials at p_new (density along dp / c^2, one factor lambda
        for the liquid mass sum (1 - a) (alpha rho) V of the box), gas as given, velocity u_new."""
        N, g = self.N, self.g
        alpha, mass, rhoe, p_old, _ = self._cell_arrays(qb, wb)
        out = np.zeros_like(qb)
        rho_new = {}
        m_old = 0.0
        m_new = 0.0
        for m in self.liq:
            mat = self.mats[m]
            rho_old = mass[m] / alpha[m]
            c2 = np.maximum(mat.sound_speed_squared_rp(rho_old, p_old), 1.0)
            r = rho_old + (p_new - p_old) / c2
            pure = alpha[m] > 0.99
            if pure.any():  # cells where this liquid was (nearly) absent: the box's liquid state along the isentrope
                rb, pb = float(np.median(rho_old[pure])), float(np.median(p_old[pure]))
                c2b = max(float(mat.sound_speed_squared_rp(rb, pb)), 1.0)
                r = np.where(alpha[m] < 0.5, rb + (p_new - pb) / c2b, r)
            rho_new[m] = r
            m_old += float(((1.0 - a_old) * mass[m] * vol).sum())
            m_new += float(((1.0 - a_new) * alpha_new[m] * r * vol).sum())
        lam = m_old / m_new if m_new > 0 else math.nan
        rho_mix = gas_mass.copy()
        e_sum = gas_rhoe.copy()
        for m in self.liq:
            mat = self.mats[m]
            r = rho_new[m] * lam
            out[m] = alpha_new[m]
            out[N + m] = alpha_new[m] * r
            out[2 * N + m] = alpha_new[m] * (r * mat.e_ref + (p_new - mat.p_ref(r)) / mat.G)
            rho_mix += out[N + m]
            e_sum += out[2 * N + m]
        out[g], out[N + g], out[2 * N + g] = alpha_new[g], gas_mass, gas_rhoe
        for d in range(3):
            out[3 * N + d] = rho_mix * u_new[..., d]
        out[3 * N + 3] = e_sum + 0.5 * rho_mix * np.einsum("...k,...k->...", u_new, u_new)
        return out, lam

    def _check_box(self, qb: np.ndarray, what: str, t: float, step: int) -> None:
        N = self.N
        ok = np.isfinite(qb).all() and (qb[N:2 * N] > 0).all() and (qb[:N] >= 0).all() and (qb[2 * N + self.g] > 0).all()
        if not ok:
            raise BlowUp("nuclei", step, t, what, "non-finite or negative fluid state after a conversion")

    def _ke(self, qb: np.ndarray, vol) -> float:
        N = self.N
        rho = qb[N:2 * N].sum(axis=0)
        mom = qb[3 * N:3 * N + 3]
        return float((0.5 * (mom * mom).sum(axis=0) / rho * vol).sum())

    # ------------------------------------------------------------------ up
    def _convert_up(self, b: int, t: float, step: int) -> bool:
        gi, cfg = self.ginfo, self.cfg
        pos = np.asarray(self._get("pos", b), dtype=float)
        R, Rd, Rdd = (float(self._get(n, b)) for n in ("R", "Rd", "Rdd"))
        R0, pg0, share = (float(self._get(n, b)) for n in ("R0", "pg0", "share"))
        onplane, ident = int(self._get("onplane", b)), int(self._get("ident", b))
        m = self.gas_mass_of(b)
        p_g = pg0 * (R0 / R) ** (3.0 * self.ncfg.polytropic_k)
        for i, code in enumerate(gi.sides):
            a, sd = divmod(i, 2)
            face = (gi.lo, gi.hi)[sd][a]
            dist = abs(pos[a] - face)
            if code == 0 and dist < R:  # the sphere would leave through an open side: stays a nucleus
                self.counts["blocked"] += 1
                self.blocked_slots.add(b)
                return False
            if code == 2 and dist < R and not (onplane >> i) & 1:  # merges with its image: onto the plane
                pos[a], onplane, share, m = face, onplane | (1 << i), 0.5 * share, 2.0 * m
                Rn = R * 2.0 ** (1.0 / 3.0)
                Rd, Rdd, R = 2.0 * R * R * Rd / (Rn * Rn), 2.0 * R * R * Rdd / (Rn * Rn), Rn
        sig, sig_dot = self._sigma(R, Rd)
        reach = self._reach(R, sig)
        box = pk.Box.around(pos, reach, gi.lo, gi.dx, gi.cells)
        geo = pk.BoxGeometry(box, gi.lo, gi.dx)
        fs = self.fs
        qb = self._gather(self.fluid.state.q, box, 0, fs.nvar)
        wb = self._gather(fs.w, box, 0, fs.nprim)
        a_old = self._gather(self.solver.field, box, 0, 1, padded=False)[0]
        self._put("active", b, 0)
        self.solver.deposit()
        a_new = self._gather(self.solver.field, box, 0, 1, padded=False)[0]
        N, g = self.N, self.g
        alpha, mass, rhoe, p_old, u_old = self._cell_arrays(qb, wb)
        V = 4.0 / 3.0 * math.pi * R**3
        liq_alpha = sum(alpha[l] for l in self.liq)
        cap = np.maximum(liq_alpha - len(self.liq) * self.alpha_min, 0.0)
        # the fluid fills (1 - alpha_nuclei) of a cell (source form): the sphere's volume, mass and energy are
        # placed in that share of the cells, and the fluid's own gas there keeps its amount (1 - a) (alpha rho) V
        veff = geo.vol * (1.0 - a_new)
        keep = (1.0 - a_old) / (1.0 - a_new)
        beta, R_used = pk.placed_fraction(geo, pos, R, share * V, cap, cfg.sub_samples, veff)
        images = pk.image_centres(pos, gi.sides, gi.lo, gi.hi, reach, onplane)
        rho_l = self.liquid.rho
        dp, du = pk.radial_sum(geo, images, lambda r: pk.near_field_difference(r, R, Rd, Rdd, sig, sig_dot, rho_l))
        rho_g = m / V
        rhoe_g = rho_g * float(self.mats[g].energy(rho_g, p_g))
        alpha_new = alpha.copy()
        scale = np.where(liq_alpha > 0, (liq_alpha - beta) / liq_alpha, 1.0)
        for l in self.liq:
            alpha_new[l] = alpha[l] * scale
        alpha_new[g] = alpha[g] + beta
        qn, lam = self._rebuild(qb, wb, alpha_new, mass[g] * keep + beta * rho_g, rhoe[g] * keep + beta * rhoe_g,
                                p_old + dp, u_old + du, a_old, a_new, geo.vol)
        self._check_box(qn, f"up-conversion of nucleus {ident} at {pos.tolist()}, box {box}", t, step)
        self._scatter(qn, box)
        ke_exact = share * 2.0 * math.pi * rho_l * R**3 * Rd**2
        dm_gas = float((qn[N + g] * veff - qb[N + g] * geo.vol * (1.0 - a_old)).sum()) - share * m
        self.counts["up"] += 1
        self.pockets.append(Pocket(ident, b, share, onplane, pos.tolist(), R, list(box.lo), list(box.hi),
                                   hist=[(t, V)], mass=m, born=t, armed=R >= cfg.down_radius * self.dxr))
        self.events.append({"kind": "up", "t": t, "step": step, "ident": ident, "R": R, "Rd": Rd, "p_gas": p_g,
                            "gas_mass_error": abs(dm_gas) / (share * m), "liquid_rescale": lam - 1.0,
                            "R_used_over_R": R_used / R, "center": pos.tolist(),
                            "ke_fraction_before": self._ke(qb, geo.vol) / ke_exact if ke_exact > 0 else math.nan,
                            "ke_fraction_after": self._ke(qn, geo.vol) / ke_exact if ke_exact > 0 else math.nan})
        log.info("nuclei: nucleus %d -> resolved gas at t = %.6e s (R = %.3e m = %.2f dx, R' = %.3g m/s), "
                 "lambda - 1 = %.2e", ident, t, R, R / self.dxr, Rd, lam - 1.0)
        return True

    # ------------------------------------------------------------- pockets
    def _measure(self, pkt: Pocket, t: float, step: int) -> dict | None:
        """The pocket's gas in its box (enlarged until the pocket fits), or None if no gas is left."""
        gi, cfg, fs = self.ginfo, self.cfg, self.fs
        box = pkt.box
        for _ in range(6):
            used = box
            qb = self._gather(self.fluid.state.q, box, 0, fs.nvar)
            if not np.isfinite(qb).all():
                raise BlowUp("nuclei", step, t, f"pocket of nucleus {pkt.ident}, box {box}", "non-finite fluid state")
            a_g = qb[self.g]
            lab, n = ndimage.label(a_g > cfg.alpha_cut)
            if n == 0:
                return None
            geo = pk.BoxGeometry(box, gi.lo, gi.dx)
            d = np.linalg.norm(geo.x - np.asarray(pkt.center), axis=-1)
            near = np.unique(lab[(d <= pkt.R + 2.0 * self.dx.max()) & (lab > 0)])
            if near.size == 0:
                return None
            vols = ndimage.sum(a_g * geo.vol, lab, near)
            comp = lab == near[int(np.argmax(vols))]
            region = ndimage.binary_dilation(comp, iterations=cfg.margin) if cfg.margin else comp
            # the ball of the component's equivalent radius plus the margin about its centroid too: gas the
            # interface smears below alpha_cut around a small, fast pocket stays counted
            w_c = np.where(comp, a_g, 0.0) * geo.vol
            c_c = (w_c[..., None] * geo.x).sum(axis=(0, 1, 2)) / max(float(w_c.sum()), 1e-300)
            r_c = (3.0 * float(w_c.sum()) / (4.0 * math.pi)) ** (1.0 / 3.0)
            region |= np.linalg.norm(geo.x - c_c, axis=-1) <= r_c + cfg.margin * float(self.dx.max())
            k, j, i = np.nonzero(comp)
            ext = [(i.min(), i.max()), (j.min(), j.max()), (k.min(), k.max())]
            grow = False
            for a in range(3):
                lo_e, hi_e = ext[a]
                n_a = box.hi[a] - box.lo[a]
                if (lo_e <= cfg.margin and box.lo[a] > 0) or (hi_e >= n_a - 1 - cfg.margin and box.hi[a] < gi.cells[a]):
                    grow = True
            if not grow:
                break
            c = 0.5 * (np.asarray(box.lo) + np.asarray(box.hi))
            half = 0.75 * (np.asarray(box.hi) - np.asarray(box.lo)) + 2
            box = pk.Box(tuple(int(max(0, math.floor(c[a] - half[a]))) for a in range(3)),
                         tuple(int(min(gi.cells[a], math.ceil(c[a] + half[a]))) for a in range(3)))
        box = used
        ex = np.where(region, np.maximum(a_g - self.alpha_min, 0.0), 0.0)
        veff = geo.vol * (1.0 - self._gather(self.solver.field, box, 0, 1, padded=False)[0])
        v_dom = float((ex * veff).sum())
        frac = np.where(a_g > 0, ex / np.where(a_g > 0, a_g, 1.0), 0.0)
        m_dom = float((frac * qb[self.N + self.g] * veff).sum())
        e_dom = float((frac * qb[2 * self.N + self.g] * veff).sum())
        if v_dom <= 0:
            return None
        cen = (ex[..., None] * veff[..., None] * geo.x).sum(axis=(0, 1, 2)) / v_dom
        share, onplane, leaving = 1.0, 0, False
        for s, code in enumerate(gi.sides):
            a, sd = divmod(s, 2)
            if not ((sd == 0 and box.lo[a] == 0) or (sd == 1 and box.hi[a] == gi.cells[a])):
                continue
            layer = [slice(None)] * 3
            layer[2 - a] = 0 if sd == 0 else -1
            first = a_g[tuple(layer)]
            if code == 2 and (first * region[tuple(layer)] > 0.5).any():
                share, onplane = 0.5 * share, onplane | (1 << s)
                cen[a] = (gi.lo, gi.hi)[sd][a]
            if code == 0 and (first * region[tuple(layer)] > cfg.alpha_cut).any():
                leaving = True
        big = int(((a_g > 0.5) & region).sum())
        return {"box": box, "geo": geo, "qb": qb, "region": region, "ex": ex, "frac": frac, "V": v_dom / share,
                "m": m_dom / share, "E": e_dom / share, "center": cen, "share": share, "onplane": onplane,
                "leaving": leaving, "big": big}

    def _check_pockets(self, t: float, step: int) -> bool:
        changed = False
        live: list[tuple[Pocket, dict]] = []
        for pkt in list(self.pockets):
            meas = self._measure(pkt, t, step)
            if meas is None:  # gas all gone (left the domain, or dissolved below alpha_cut into the grid)
                self.pockets.remove(pkt)
                self.counts["left"] += 1
                self.gas_left += pkt.mass * pkt.share
                continue
            pkt.box_lo, pkt.box_hi = list(meas["box"].lo), list(meas["box"].hi)
            pkt.center, pkt.share, pkt.onplane = meas["center"].tolist(), meas["share"], meas["onplane"]
            pkt.R = (3.0 * meas["V"] / (4.0 * math.pi)) ** (1.0 / 3.0)
            pkt.mass = meas["m"]
            pkt.hist = (pkt.hist + [(t, meas["V"])])[-5:]
            pkt.armed = pkt.armed or pkt.R >= self.cfg.down_radius * self.dxr
            live.append((pkt, meas))
        for (p1, _), (p2, _) in [(x, y) for i, x in enumerate(live) for y in live[i + 1:]]:
            if p1 in self.pockets and p2 in self.pockets and \
                    np.linalg.norm(np.subtract(p1.center, p2.center)) < max(p1.R, p2.R):
                keep, drop = (p1, p2) if p1.ident <= p2.ident or p2.ident < 0 else (p2, p1)
                self.pockets.remove(drop)
                self.counts["merged"] += 1
        for pkt, meas in live:
            if pkt not in self.pockets or meas["leaving"] or len(pkt.hist) < 3 or not pkt.armed:
                continue
            vdot, vddot = pk.volume_rate(pkt.hist)
            small = pkt.R < self.cfg.down_radius * self.dxr or meas["big"] <= self.cfg.down_cells
            if vdot < 0 and small:
                self._convert_down(pkt, meas, vdot, vddot, t, step)
                changed = True
        return changed

    def _free_slot(self) -> int:
        s = self.solver
        if s.used >= s.capacity:
            raise BlowUp("nuclei", -1, math.nan, "conversion", f"no free nucleus slot (capacity {s.capacity}); "
                         "raise nuclei.conversion.spare_slots or nuclei.capacity")
        b = s.used
        s.used += 1
        self._put("ident", b, b)
        return b

    # ---------------------------------------------------------------- down
    def _convert_down(self, pkt: Pocket, meas: dict, vdot: float, vddot: float, t: float, step: int) -> None:
        gi, fs, N, g = self.ginfo, self.fs, self.N, self.g
        box, geo, qb, region, ex, frac = (meas[k] for k in ("box", "geo", "qb", "region", "ex", "frac"))
        V, m, E, share, onplane = meas["V"], meas["m"], meas["E"], meas["share"], meas["onplane"]
        cen = np.asarray(meas["center"])
        R = (3.0 * V / (4.0 * math.pi)) ** (1.0 / 3.0)
        p_g = self.G * E / V
        Rd = vdot / (4.0 * math.pi * R * R)
        Rdd = (vddot - 8.0 * math.pi * R * Rd * Rd) / (4.0 * math.pi * R * R)
        wb = self._gather(fs.w, box, 0, fs.nprim)
        alpha, mass, rhoe, p_old, u_old = self._cell_arrays(qb, wb)
        sig, sig_dot = self._sigma(R, Rd)
        reach = self._reach(R, sig)
        images = pk.image_centres(cen, gi.sides, gi.lo, gi.hi, reach, onplane)
        rho_l = self.liquid.rho
        dist = np.linalg.norm(geo.x - cen, axis=-1)
        liquid_cells = (~region) & (sum(alpha[l] for l in self.liq) > 0.999) & (dist > R + 1.5 * self.dx.max())
        c_max = 0.3 * self.liquid.c  # the nucleus ODE is no model past Mach ~0.3: clip (counted)
        if abs(Rd) > c_max:
            Rd = math.copysign(c_max, Rd)
            self.counts["rate_clipped"] = self.counts.get("rate_clipped", 0) + 1
        Q = 4.0 * math.pi * R * R * Rd
        fitted = False
        if liquid_cells.sum() >= 8:
            p_inf, B = pk.fit_far_pressure(p_old, geo, images, liquid_cells, Q, rho_l)
            pl = p_old[liquid_cells]
            fitted = bool(pl.min() - 0.1 * np.ptp(pl) <= p_inf <= pl.max() + 0.1 * np.ptp(pl))
            if fitted:
                Rdd = (B / rho_l - 2.0 * R * Rd * Rd) / (R * R)
        if not fitted:  # too few liquid cells or a fit outside the liquid's pressures: Rayleigh-Plesset instead
            p_inf = float(np.median(p_old[liquid_cells])) if liquid_cells.any() else p_g
            Rdd = ((p_g - p_inf) / rho_l - 1.5 * Rd * Rd) / R
        wgt = ex * geo.vol
        vel = (wgt[..., None] * u_old).sum(axis=(0, 1, 2)) / max(float(wgt.sum()), 1e-300)
        for s in range(6):
            if (onplane >> s) & 1:
                vel[s // 2] = 0.0
        b = pkt.slot if pkt.slot >= 0 else self._free_slot()
        R0 = float(self._get("R0", b)) if pkt.slot >= 0 else R
        pg0 = p_g * (R / R0) ** (3.0 * self.ncfg.polytropic_k)
        a_old = self._gather(self.solver.field, box, 0, 1, padded=False)[0]
        for name, value in (("pos", cen), ("vel", vel), ("R", R), ("Rd", Rd), ("Rdd", Rdd), ("R0", R0),
                            ("pg0", pg0), ("share", share), ("onplane", onplane), ("hlast", 0.0), ("p_old", p_inf),
                            ("p_new", p_inf), ("pself", rho_l * (R * R * Rdd + 2 * R * Rd * Rd) / (sig * math.sqrt(math.pi))),
                            ("active", 1)):
            self._put(name, b, value)
        self.mass[b] = m
        self.solver.deposit()
        a_new = self._gather(self.solver.field, box, 0, 1, padded=False)[0]
        omega = math.sqrt(3.0 * self.ncfg.polytropic_k * p_g / rho_l) / R
        om = self.solver.omega.numpy()
        if omega > om[0]:
            self.solver.omega.assign(np.array([omega]))
        dp, du = pk.radial_sum(geo, images, lambda r: pk.near_field_difference(r, R, Rd, Rdd, sig, sig_dot, rho_l))
        ps, us = pk.radial_sum(geo, images, lambda r: pk.smoothed_field(r, R, Rd, Rdd, sig, sig_dot, rho_l))
        p_new = np.where(region, p_inf + ps, p_old - dp)
        u_new = u_old - du  # 'shifted': the sharp field off, the smoothed one on, everywhere
        if self.cfg.down_velocity == "region":  # the pocket's cells: its mean velocity + the smoothed source flow
            u_new = np.where(region[..., None], vel + us, u_new)
        liq_alpha = sum(alpha[l] for l in self.liq)
        alpha_new = alpha.copy()
        for l in self.liq:
            alpha_new[l] = alpha[l] + ex * np.where(liq_alpha > 0, alpha[l] / liq_alpha, 1.0 / len(self.liq))
        alpha_new[g] = alpha[g] - ex
        keep = (1.0 - a_old) / (1.0 - a_new)
        qn, lam = self._rebuild(qb, wb, alpha_new, mass[g] * (1.0 - frac) * keep, rhoe[g] * (1.0 - frac) * keep,
                                p_new, u_new, a_old, a_new, geo.vol)
        self._check_box(qn, f"down-conversion of the pocket of nucleus {pkt.ident} at {cen.tolist()}, box {box}", t, step)
        self._scatter(qn, box)
        dm_gas = share * m - float((qb[N + g] * (1.0 - a_old) * geo.vol - qn[N + g] * (1.0 - a_new) * geo.vol).sum())
        ke_exact = share * 2.0 * math.pi * rho_l * R**3 * Rd**2
        self.pockets.remove(pkt)
        self.counts["down"] += 1
        self.events.append({"kind": "down", "t": t, "step": step, "ident": pkt.ident, "slot": b, "R": R, "Rd": Rd,
                            "gas_mass_error": abs(dm_gas) / (share * m), "liquid_rescale": lam - 1.0,
                            "p_inf": p_inf, "p_gas": p_g, "center": cen.tolist(),
                            "ke_fraction_before": self._ke(qb, geo.vol) / ke_exact if ke_exact > 0 else math.nan,
                            "ke_fraction_after": self._ke(qn, geo.vol) / ke_exact if ke_exact > 0 else math.nan})
        log.info("nuclei: resolved gas -> nucleus %d at t = %.6e s (R = %.3e m = %.2f dx, R' = %.3g m/s, "
                 "p_g = %.4g Pa, p_inf = %.4g Pa), lambda - 1 = %.2e", b, t, R, R / self.dxr, Rd, p_g, p_inf, lam - 1.0)

    # ---------------------------------------------------------------- scan
    def _scan(self, t: float) -> None:
        """Adopt small gas pockets nobody tracks (initial bubbles, fragments): R_eq < 2 max(up, down) dx_ref."""
        gi = self.ginfo
        full = pk.Box((0, 0, 0), tuple(gi.cells))
        a_g = self._gather(self.fluid.state.q, full, self.g, 1)[0]
        lab, n = ndimage.label(a_g > self.cfg.alpha_cut)
        if n == 0:
            return
        vol = float(np.prod(self.dx))
        sums = ndimage.sum(np.maximum(a_g - self.alpha_min, 0.0) * vol, lab, np.arange(1, n + 1))
        cents = ndimage.center_of_mass(np.maximum(a_g - self.alpha_min, 0.0), lab, np.arange(1, n + 1))
        limit = 2.0 * max(self.cfg.up_radius, self.cfg.down_radius) * self.dxr
        for v, c in zip(sums, cents):
            x = np.asarray(gi.lo) + (np.asarray(c[::-1]) + 0.5) * self.dx
            R = (3.0 * v / (4.0 * math.pi)) ** (1.0 / 3.0)
            if R > limit or any(np.linalg.norm(x - np.asarray(p.center)) < p.R + 2 * self.dx.max() for p in self.pockets):
                continue
            box = pk.Box.around(x, R + (self.cfg.margin + 3) * self.dx.max(), gi.lo, gi.dx, gi.cells)
            self.pockets.append(Pocket(-1, -1, 1.0, 0, x.tolist(), R, list(box.lo), list(box.hi), hist=[], born=t))
            self.counts["adopted"] += 1

    # -------------------------------------------------------------- output
    def _record(self, t: float) -> None:
        """R_eq of nucleus id 0 (nucleus or pocket) and the pressure at fluid probe 0, every step."""
        s = self.solver
        if s.used and int(self._get("active", 0)):
            self.track.append((t, float(self._get("R", 0)), 0))
        else:
            p0 = next((p for p in self.pockets if p.ident == 0), None)
            if p0 is not None:
                self.track.append((t, p0.R, 1))
        if self.probe_cell is not None:
            i, j, k = self.probe_cell
            w = self._gather(self.fs.w, pk.Box((i, j, k), (i + 1, j + 1, k + 1)), 2 * self.N + 3, 1)
            self.probe.append((t, float(w.ravel()[0])))

    def total_gas_mass(self) -> float:
        """Gas mass of the nuclei (share of each) plus the gas material of the fluid, sum (1 - alpha_nuclei)
        (alpha rho)_gas V (the fluid fills 1 - alpha_nuclei of a cell) [kg] (host copies)."""
        s = self.solver
        n = s.used
        act = s.active.numpy()[:n] != 0
        R0, pg0, share = s.R0.numpy()[:n], s.pg0.numpy()[:n], s.share.numpy()[:n]
        m = pg0 * 4.0 / 3.0 * math.pi * R0**3 / (self.cfg.gas_constant * self.cfg.gas_temperature)
        for b, mb in self.mass.items():
            if b < n:
                m[b] = mb
        nuc = float((share * m)[act].sum())
        if self.fluid is None:
            return math.nan
        q = self.fs.grid.interior(self.fluid.state.q.numpy())
        a = s.field.numpy()[0]
        return nuc + float((q[self.N + self.g].astype(np.float64) * (1.0 - a) * self.fs.grid.cell_volumes()).sum())

    def sample(self) -> dict[str, float]:
        return {"conversion_pockets": float(len(self.pockets)), "conversion_gas_mass": self.total_gas_mass()}

    def summary(self, series: dict[str, np.ndarray]) -> dict[str, tuple[float, str]]:
        return report.summarize(self, series)

    def state_dict(self) -> dict[str, np.ndarray]:
        d = {"mass": {str(k): v for k, v in self.mass.items()}, "pockets": [asdict(p) for p in self.pockets],
             "counts": self.counts, "blocked": sorted(self.blocked_slots), "events": self.events,
             "track": self.track, "probe": self.probe, "gas_left": self.gas_left}
        return {"json": np.frombuffer(json.dumps(d).encode(), dtype=np.uint8).copy()}

    def load_state_dict(self, d: dict[str, np.ndarray]) -> None:
        if "json" not in d:
            return
        s = json.loads(np.asarray(d["json"], dtype=np.uint8).tobytes().decode())
        self.mass = {int(k): float(v) for k, v in s["mass"].items()}
        self.pockets = [Pocket(**p) for p in s["pockets"]]
        self.counts, self.blocked_slots, self.events = s["counts"], set(s["blocked"]), s["events"]
        self.track = [tuple(x) for x in s["track"]]
        self.probe = [tuple(x) for x in s["probe"]]
        self.gas_left = float(s["gas_left"])


def from_case(module, case) -> Conversion | None:
    """The Conversion of a NucleiModule (duck-typed: solver, liquid, ginfo) for ``case.nuclei.conversion``."""
    nc = case.nuclei
    cfg = getattr(nc, "conversion", None)
    if cfg is None:
        return None
    g = module.ginfo
    probe = None
    pts = case.fluid.probes.points
    if nc.reference_ode and pts:
        probe = tuple(int(np.clip(math.floor((pts[0][a] - g.lo[a]) / g.dx[a]), 0, g.cells[a] - 1)) for a in range(3))
    s = module.solver
    ref = None
    if nc.reference_ode and s.used:
        ref = {"R0": float(s.R0.numpy()[0]), "pg0": float(s.pg0.numpy()[0]), "driving": case.driving,
               "t_end": case.time.t_end}
    return Conversion(cfg, nc, s, module.liquid, g, gas_material_index(cfg, case.fluid), track=bool(nc.reference_ode),
                      probe_cell=probe, reference=ref)


__all__ = ["Conversion", "Pocket", "from_case"]
