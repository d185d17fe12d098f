"""Taichi kernels of the explicit MPM coating (2D plane strain and axisymmetric r-z).

Scheme (one MPM sub-step, in the order the driver calls them):

    clear_grid -> p2g -> fold_axis [-> fold_substrate] -> grid_update -> g2p
    [-> jbar_p2g] -> stress_update

* Transfers: APIC (Jiang et al. 2015) with quadratic B-splines, forces in the
  MLS-MPM form (Hu et al. 2018): f_i = -sum_p V0_p tau_p D^-1 (x_i - x_p) w_ip,
  D^-1 = 4/dx^2; in r-z the hoop term -V0_p tau_tt w_ip / r_p is added to f_r.
  The particle affine matrix C_p is the velocity gradient used for F.  APIC
  keeps angular momentum and dissipates little (unlike PIC) without FLIP's
  ringing; quadratic splines avoid the cell-crossing noise of linear shapes.
* Kinematics: F <- (I + dt C) F in plane; hoop stretch F_tt = r / r0 exactly.
  The elastic left Cauchy-Green tensor b_e = F_e F_e^T is pushed forward with
  the same increment and then corrected by the material update.
* Stress: Hencky (log-strain) elasticity, tau = K ln(J_bar) I + dev tau.
  F-bar: J_bar is J smoothed through the grid, J_bar_p = sum_i w_ip
  (sum_q w_iq m_q J_q / sum_q w_iq m_q); the isochoric part comes from the
  particle's own b_e, so this is F_bar = (J_bar/J)^(1/3) F.  Johnson-Cook: J2
  radial return in principal log strains, rate term with the plastic strain
  rate, solved by a bracketed Newton; viscoelastic: one Maxwell branch,
  recursive update exact for a piecewise-linear strain history.
* Symmetry at x = 0 (axis / symmetry plane): the ghost node columns x < 0 are
  folded onto their mirrors with v_x odd and v_z even; node x = 0 has v_x = 0.
  A rigid substrate is its image the same way (bonded: v odd about z = 0), so
  the interpolated velocity vanishes exactly on the interface, not dx/2 below;
  a slip outer side x = W is a mirror plane like x = 0.
* Impact wall (bottom 'contact'): a rigid, frictionless, one-sided wall at
  z = 0.  No image is folded in; every node on or below the wall keeps its
  tangential velocity and has its normal velocity clipped to v_z >= 0, so the
  body is stopped where it presses on the wall and released where it pulls away
  (the usual MPM rigid-boundary treatment; the wall is smeared over the
  B-spline support, about one cell).  Optional Coulomb friction mu: a node
  whose normal velocity was clipped by dv_n loses up to mu dv_n of its
  tangential speed (never reversing it), the impulse form of |f_t| <= mu f_n.
* Traction: top particles carry the Nanson area vector cof(F) N A0 and push
  -p(x) that vector onto the grid.  Dashpots (rho c_p v_n, rho c_s v_t per
  area, Lysmer & Kuhlemeyer 1969) are integrated implicitly on the grid.
* Failure: a particle whose plastic strain (or largest principal log strain)
  reaches its limit is flagged FAILED; it drops out of every transfer (no mass,
  no stress) and is counted as removed material.

Every kernel takes ndarrays, so one compiled kernel serves every solver
instance; scalar parameters live in the float array ``prm`` and the int array
``ipm`` (indices below).
"""


import taichi as ti

# float parameter slots
DX, INV_DX, WIDTH, RHO, BULK, SHEAR, G0, TAU, JC_A, JC_B, JC_N, JC_C, JC_M = range(13)
T_REF, T_MELT, REF_RATE, RATE_MIN, SPEC_HEAT, BETA, FAIL_EP, FAIL_STRAIN = range(13, 21)
TAB_DR, IMP_P, IMP_S, HP, WALL_MU = range(21, 26)
N_FLOAT = 26
# int parameter slots
GOFF, AXISYM, MODEL, FBAR, BOTTOM, SIDE, NX, NY, NTAB, SIDE_NODE = range(10)
N_INT = 10
# codes
ELASTIC, VISCO, JC = 0, 1, 2
B_BONDED, B_ABSORBING, B_FREE, B_SLIP, B_CONTACT = 0, 1, 2, 3, 4
S_ABSORBING, S_FREE, S_SLIP = 0, 1, 2
TOP, SIDEF, BOTTOMF, FAILED = 1, 2, 4, 8

ND = ti.types.ndarray()


@ti.func
def _weights(x, inv_dx, goff):
    """Quadratic B-spline base node and weights for position x (grid has goff ghost nodes)."""
    xg = x * inv_dx + goff
    base = ti.cast(ti.floor(xg - 0.5), ti.i32)
    fx = xg - base
    w = ti.Matrix.rows([0.5 * (1.5 - fx) ** 2, 0.75 - (fx - 1.0) ** 2, 0.5 * (fx - 0.5) ** 2])
    return base, fx, w


@ti.func
def _node_velocity(gv: ti.template(), i, j, goff, bottom, side, side_node):
    """Grid velocity, read through the mirrors: x = 0 (v_x odd, v_z even), a slip
    outer side x = W (same), and a rigid substrate z = 0 (bonded: both odd; slip:
    v_z odd, v_x even)."""
    ii = i
    jj = j
    sx = 1.0
    sz = 1.0
    if i < goff:
        ii = 2 * goff - i
        sx = -1.0
    elif side == S_SLIP and i > side_node:
        ii = 2 * side_node - i
        sx = -1.0
    if j < goff and (bottom == B_BONDED or bottom == B_SLIP):
        jj = 2 * goff - j
        sz = -sz
        if bottom == B_BONDED:
            sx = -sx
    m = gv[ii, jj]
    return ti.Vector([sx * m[0], sz * m[1]])


@ti.kernel
def clear_grid(gm: ND, gv: ND, gd: ND, gj: ND):
    """Zero grid mass, momentum, dashpot coefficients and the F-bar sums."""
    for i, j in gm:
        gm[i, j] = 0.0
        gv[i, j] = ti.Vector([0.0, 0.0])
        gd[i, j] = ti.Vector([0.0, 0.0])
        gj[i, j] = ti.Vector([0.0, 0.0])


@ti.kernel
def p2g(x: ND, x0: ND, v: ND, C: ND, F: ND, tau: ND, vol0: ND, mass: ND, state: ND, ptab: ND,
        gm: ND, gv: ND, gd: ND, prm: ND, ipm: ND, dt: float, pscale: float):
    """Scatter m, m (v + C dx) + dt f_int + dt f_traction, and dashpot coefficients."""
    inv_dx = prm[INV_DX]
    dx = prm[DX]
    goff = ipm[GOFF]
    axisym = ipm[AXISYM]
    for p in x:
        st = state[p]
        if st & FAILED == 0:
            xp = x[p]
            base, fx, wq = _weights(xp, inv_dx, goff)
            t4 = tau[p]
            tmat = ti.Matrix([[t4[0], t4[2]], [t4[2], t4[1]]])
            stress = -vol0[p] * 4.0 * inv_dx * inv_dx * tmat
            hoop = 0.0
            if axisym == 1:
                hoop = -vol0[p] * t4[3] / ti.max(xp[0], 1e-3 * dx)
            mp = mass[p]
            affine = mp * C[p]
            fext = ti.Vector([0.0, 0.0])
            if st & TOP != 0:
                # Nanson: cof(F2) e_z * A (the hoop stretch is inside A = r * hp in r-z)
                Fp = F[p]
                area = vol0[p] / prm[HP]
                if axisym == 1:
                    area *= xp[0] / x0[p][0]  # hoop stretch of the face
                nA = ti.Vector([-Fp[1, 0], Fp[0, 0]]) * area
                s = xp[0] / prm[TAB_DR]
                k = ti.cast(ti.floor(s), ti.i32)
                pr = 0.0
                if k < ipm[NTAB] - 1:
                    a = s - k
                    pr = (1.0 - a) * ptab[k] + a * ptab[k + 1]
                fext = -pscale * pr * nA
            dmp = ti.Vector([0.0, 0.0])
            if st & SIDEF != 0 and ipm[SIDE] == S_ABSORBING:
                dmp += ti.Vector([prm[IMP_P], prm[IMP_S]]) * vol0[p] / prm[HP]
            if st & BOTTOMF != 0 and ipm[BOTTOM] == B_ABSORBING:
                dmp += ti.Vector([prm[IMP_S], prm[IMP_P]]) * vol0[p] / prm[HP]
            damped = dmp.norm_sqr() > 0.0  # only boundary particles pay for the dashpot atomics
            for a, b in ti.static(ti.ndrange(3, 3)):
                wa = wq[a, 0]
                wb = wq[b, 1]
                w = wa * wb
                dpos = (ti.Vector([a, b]) - fx) * dx
                f = stress @ dpos
                f[0] += hoop
                ni = base[0] + a
                nj = base[1] + b
                gv[ni, nj] += w * (mp * v[p] + affine @ dpos + dt * (f + fext))
                gm[ni, nj] += w * mp
                if damped:
                    gd[ni, nj] += w * dmp


@ti.kernel
def fold_axis(gm: ND, gv: ND, gd: ND, ipm: ND):
    """Fold the ghost columns x < 0 (and x > W for a slip side) onto their mirrors
    (v_x odd, v_z even about the plane).

    With v_{-k} tied to the mirror value, the basis of the kept node k is N_k +/- N_{-k},
    so its mass, momentum and force receive the ghost's (signed) share.
    """
    g = ipm[GOFF]
    sn = ipm[SIDE_NODE]
    for j in range(ipm[NY]):
        for k in ti.static(range(1, 3)):
            gm[g + k, j] += gm[g - k, j]
            pg = gv[g - k, j]
            gv[g + k, j] += ti.Vector([-pg[0], pg[1]])
            gd[g + k, j] += gd[g - k, j]
        if ipm[SIDE] == S_SLIP:  # the outer slip side is a mirror plane too
            for k in ti.static(range(1, 3)):
                gm[sn - k, j] += gm[sn + k, j]
                pg = gv[sn + k, j]
                gv[sn - k, j] += ti.Vector([-pg[0], pg[1]])
                gd[sn - k, j] += gd[sn + k, j]


@ti.kernel
def fold_substrate(gm: ND, gv: ND, gd: ND, ipm: ND):
    """Fold the ghost rows z < 0 onto z > 0 for a rigid substrate (image of the layer):
    bonded, v odd about z = 0 (v = 0 on the interface); slip, v_z odd and v_x even."""
    g = ipm[GOFF]
    sx = -1.0 if ipm[BOTTOM] == B_BONDED else 1.0
    for i in range(g, ipm[NX]):
        for k in ti.static(range(1, 3)):
            gm[i, g + k] += gm[i, g - k]
            pg = gv[i, g - k]
            gv[i, g + k] += ti.Vector([sx * pg[0], -pg[1]])
            gd[i, g + k] += gd[i, g - k]


@ti.kernel
def grid_update(gm: ND, gv: ND, gd: ND, prm: ND, ipm: ND, dt: float):
    """v = (m v + dt f) / (m + dt d) per component, then the boundary conditions."""
    g = ipm[GOFF]
    nx = ipm[NX]
    ny = ipm[NY]
    for i, j in gm:
        m = gm[i, j]
        vel = ti.Vector([0.0, 0.0])
        ghost_row = j < g and (ipm[BOTTOM] == B_BONDED or ipm[BOTTOM] == B_SLIP)
        ghost_col = i < g or (ipm[SIDE] == S_SLIP and i > ipm[SIDE_NODE])
        if m > 0.0 and not ghost_col and not ghost_row:
            d = gd[i, j]
            pm = gv[i, j]
            vel = ti.Vector([pm[0] / (m + dt * d[0]), pm[1] / (m + dt * d[1])])
            if i == g:
                vel[0] = 0.0  # axis / symmetry plane
            if j == g:
                if ipm[BOTTOM] == B_BONDED:
                    vel = ti.Vector([0.0, 0.0])
                elif ipm[BOTTOM] == B_SLIP:
                    vel[1] = 0.0
            if ipm[SIDE] == S_SLIP and i == ipm[SIDE_NODE]:
                vel[0] = 0.0
            if j <= g and ipm[BOTTOM] == B_CONTACT and vel[1] < 0.0:
                # one-sided rigid wall: no motion into it; Coulomb friction from the normal impulse
                slip = ti.abs(vel[0]) - prm[WALL_MU] * (-vel[1])
                vel[0] = ti.max(slip, 0.0) * (1.0 if vel[0] >= 0.0 else -1.0)
                vel[1] = 0.0
            if i >= nx - 2 or j >= ny - 2 or j < 2:
                vel = ti.Vector([0.0, 0.0])  # grid edge: keep particles inside
        gv[i, j] = vel


@ti.kernel
def g2p(x: ND, x0: ND, v: ND, C: ND, F: ND, be: ND, J: ND, state: ND, gv: ND,
        prm: ND, ipm: ND, vmax: ND, dt: float):
    """Gather v and C = D^-1 sum w v_i dx^T; push F, b_e, x forward; track max |v|."""
    inv_dx = prm[INV_DX]
    dx = prm[DX]
    goff = ipm[GOFF]
    axisym = ipm[AXISYM]
    for p in x:
        if state[p] & FAILED == 0:
            xp = x[p]
            base, fx, wq = _weights(xp, inv_dx, goff)
            vn = ti.Vector([0.0, 0.0])
            Cn = ti.Matrix([[0.0, 0.0], [0.0, 0.0]])
            for a, b in ti.static(ti.ndrange(3, 3)):
                wa = wq[a, 0]
                wb = wq[b, 1]
                w = wa * wb
                dpos = ti.Vector([a, b]) - fx
                node = base + ti.Vector([a, b])
                gvel = _node_velocity(gv, node[0], node[1], goff, ipm[BOTTOM], ipm[SIDE], ipm[SIDE_NODE])
                vn += w * gvel
                Cn += 4.0 * inv_dx * w * gvel.outer_product(dpos)
            v[p] = vn
            C[p] = Cn
            f = ti.Matrix([[1.0, 0.0], [0.0, 1.0]]) + dt * Cn
            Fn = f @ F[p]
            F[p] = Fn
            xn = xp + dt * vn
            lo = (1.0 - goff) * dx
            xn = ti.Vector([ti.min(ti.max(xn[0], lo), (ipm[NX] - goff - 3) * dx),
                            ti.min(ti.max(xn[1], lo), (ipm[NY] - goff - 3) * dx)])
            if axisym == 1:
                xn[0] = ti.max(xn[0], 1e-3 * dx)  # never cross the axis
            ftt = 1.0
            jtt = 1.0
            if axisym == 1:
                ftt = xn[0] / xp[0]
                jtt = xn[0] / x0[p][0]
            x[p] = xn
            J[p] = Fn.determinant() * jtt
            b4 = be[p]
            bm = ti.Matrix([[b4[0], b4[2]], [b4[2], b4[1]]])
            bm = f @ bm @ f.transpose()
            be[p] = ti.Vector([bm[0, 0], bm[1, 1], 0.5 * (bm[0, 1] + bm[1, 0]), b4[3] * ftt * ftt])
            ti.atomic_max(vmax[0], vn.norm())


@ti.kernel
def jbar_p2g(x: ND, mass: ND, J: ND, state: ND, gj: ND, prm: ND, ipm: ND):
    """Scatter (m, m J) for the F-bar average of J."""
    inv_dx = prm[INV_DX]
    goff = ipm[GOFF]
    for p in x:
        if state[p] & FAILED == 0:
            base, fx, wq = _weights(x[p], inv_dx, goff)
            for a, b in ti.static(ti.ndrange(3, 3)):
                wa = wq[a, 0]
                wb = wq[b, 1]
                gj[base[0] + a, base[1] + b] += wa * wb * mass[p] * ti.Vector([1.0, J[p]])


@ti.func
def _flow_stress(prm: ti.template(), ep, rate, temp):
    """Johnson-Cook eq. 31-32: (A + B ep^n)(1 + C ln max(rate/rate0, r_min))(1 - T*^m)."""
    ratio = ti.max(rate / prm[REF_RATE], prm[RATE_MIN])
    tstar = ti.min(ti.max((temp - prm[T_REF]) / (prm[T_MELT] - prm[T_REF]), 0.0), 1.0)
    return (prm[JC_A] + prm[JC_B] * ti.pow(ti.max(ep, 0.0), prm[JC_N])) \
        * (1.0 + prm[JC_C] * ti.log(ratio)) * (1.0 - ti.pow(tstar, prm[JC_M]))


@ti.func
def _flow_slope(prm: ti.template(), ep, dg, dt, temp):
    """d sigma_y / d dg at plastic increment dg (rate = dg/dt), kinks taken one-sided."""
    rate = dg / dt
    ratio = ti.max(rate / prm[REF_RATE], prm[RATE_MIN])
    tstar = ti.min(ti.max((temp - prm[T_REF]) / (prm[T_MELT] - prm[T_REF]), 0.0), 1.0)
    theta = 1.0 - ti.pow(tstar, prm[JC_M])
    e = ti.max(ep + dg, 1e-12)
    hard = prm[JC_A] + prm[JC_B] * ti.pow(e, prm[JC_N])
    dhard = prm[JC_B] * prm[JC_N] * ti.pow(e, prm[JC_N] - 1.0)
    rfac = 1.0 + prm[JC_C] * ti.log(ratio)
    drfac = 0.0
    if rate / prm[REF_RATE] > prm[RATE_MIN]:
        drfac = prm[JC_C] / dg
    return (dhard * rfac + hard * drfac) * theta


@ti.func
def _return_map(prm: ti.template(), q_tr, ep, temp, gshear, dt):
    """Plastic multiplier dg > 0 with q_tr - 3 G dg = sigma_y(ep + dg, dg/dt, T).

    Solved for x = ln(dg): the rate term makes the residual logarithmic in dg, so
    Newton in x converges in a few steps where Newton in dg crawls.  The residual
    falls monotonically in x; it is <= 0 at the rate-free increment (the rate
    factor is >= 1), which is the upper end of the bracket.  The first guess
    inverts the rate factor alone: dg ~ dt rate0 exp((q/sigma_0 - 1)/C).
    """
    hi = (q_tr - _flow_stress(prm, ep, 0.0, temp)) / (3.0 * gshear)
    xhi = ti.log(hi)
    xlo = xhi - 60.0
    x = xhi
    s0 = _flow_stress(prm, ep, 0.0, temp)
    if prm[JC_C] > 0.0 and s0 > 0.0:
        guess = ti.log(prm[REF_RATE] * prm[RATE_MIN] * dt) + ti.max(q_tr / s0 - 1.0, 0.0) / prm[JC_C]
        x = ti.min(xhi, ti.max(guess, xlo + 1.0))
    for _ in range(40):
        dg = ti.exp(x)
        r = q_tr - 3.0 * gshear * dg - _flow_stress(prm, ep + dg, dg / dt, temp)
        if ti.abs(r) <= 1e-10 * q_tr:
            break
        if r > 0.0:
            xlo = x
        else:
            xhi = x
        slope = -(3.0 * gshear + _flow_slope(prm, ep, dg, dt, temp)) * dg
        nxt = x - r / slope
        if not (nxt > xlo and nxt < xhi):
            nxt = 0.5 * (xlo + xhi)
        step = ti.abs(nxt - x)
        x = nxt
        if step <= 1e-7:
            break
    return ti.exp(x)


@ti.kernel
def stress_update(x: ND, C: ND, be: ND, J: ND, ep: ND, temp: ND, visc: ND, tau: ND, vm: ND, jbar: ND,
                  state: ND, gj: ND, prm: ND, ipm: ND, dt: float):
    """Constitutive update on the trial b_e; writes Kirchhoff tau, von Mises stress and J_bar."""
    inv_dx = prm[INV_DX]
    goff = ipm[GOFF]
    model = ipm[MODEL]
    K = prm[BULK]
    G = prm[SHEAR]
    for p in x:
        if state[p] & FAILED == 0:
            jb = J[p]
            if ipm[FBAR] == 1:
                base, fx, wq = _weights(x[p], inv_dx, goff)
                acc = 0.0
                for a, b in ti.static(ti.ndrange(3, 3)):
                    wa = wq[a, 0]
                    wb = wq[b, 1]
                    s = gj[base[0] + a, base[1] + b]
                    if s[0] > 0.0:
                        acc += wa * wb * s[1] / s[0]
                jb = acc
            b4 = be[p]
            # principal values and directions of the in-plane 2x2 block
            mean = 0.5 * (b4[0] + b4[1])
            half = 0.5 * (b4[0] - b4[1])
            rad = ti.sqrt(half * half + b4[2] * b4[2])
            phi = 0.5 * ti.atan2(2.0 * b4[2], b4[0] - b4[1])
            c = ti.cos(phi)
            sn = ti.sin(phi)
            e1 = 0.5 * ti.log(mean + rad)
            e2 = 0.5 * ti.log(mean - rad)
            e3 = 0.5 * ti.log(b4[3])
            vol = e1 + e2 + e3
            d1 = e1 - vol / 3.0
            d2 = e2 - vol / 3.0
            d3 = e3 - vol / 3.0
            # deviatoric Kirchhoff stress in the principal frame (elastic, JC) or r-z frame (visco)
            s11 = 0.0
            s22 = 0.0
            s12 = 0.0
            s33 = 0.0
            if model == VISCO:
                dm = ti.Matrix([[c * c * d1 + sn * sn * d2, c * sn * (d1 - d2)],
                                [c * sn * (d1 - d2), sn * sn * d1 + c * c * d2]])
                h4 = ti.Vector([visc[p, 0], visc[p, 1], visc[p, 2], visc[p, 3]])
                o4 = ti.Vector([visc[p, 4], visc[p, 5], visc[p, 6], visc[p, 7]])
                W = 0.5 * (C[p] - C[p].transpose())
                hm = ti.Matrix([[h4[0], h4[2]], [h4[2], h4[1]]])
                om = ti.Matrix([[o4[0], o4[2]], [o4[2], o4[1]]])
                hm += dt * (W @ hm - hm @ W)  # co-rotate the stored tensors (Jaumann)
                om += dt * (W @ om - om @ W)
                ea = ti.exp(-dt / prm[TAU])
                bb = (1.0 - ea) * prm[TAU] / dt
                gd2 = 2.0 * (prm[G0] - G) * bb
                hm = ea * hm + gd2 * (dm - om)
                h33 = ea * h4[3] + gd2 * (d3 - o4[3])
                for k in ti.static(range(4)):
                    visc[p, k] = (hm[0, 0], hm[1, 1], 0.5 * (hm[0, 1] + hm[1, 0]), h33)[k]
                    visc[p, 4 + k] = (dm[0, 0], dm[1, 1], dm[0, 1], d3)[k]
                sm = 2.0 * G * dm + hm
                s11 = sm[0, 0]
                s22 = sm[1, 1]
                s12 = 0.5 * (sm[0, 1] + sm[1, 0])
                s33 = 2.0 * G * d3 + h33
            else:
                t1 = 2.0 * G * d1
                t2 = 2.0 * G * d2
                t3 = 2.0 * G * d3
                q = ti.sqrt(1.5 * (t1 * t1 + t2 * t2 + t3 * t3))
                if model == JC:
                    sy0 = _flow_stress(prm, ep[p], 0.0, temp[p])
                    if q > sy0:
                        dg = _return_map(prm, q, ep[p], temp[p], G, dt)
                        sy = _flow_stress(prm, ep[p] + dg, dg / dt, temp[p])
                        scale = 1.0 - 3.0 * G * dg / q
                        t1 *= scale
                        t2 *= scale
                        t3 *= scale
                        ep[p] += dg
                        temp[p] += prm[BETA] * sy * dg / (prm[RHO] * prm[SPEC_HEAT])
                        d1 = t1 / (2.0 * G)
                        d2 = t2 / (2.0 * G)
                        d3 = t3 / (2.0 * G)
                        l1 = ti.exp(2.0 * (d1 + vol / 3.0))
                        l2 = ti.exp(2.0 * (d2 + vol / 3.0))
                        be[p] = ti.Vector([c * c * l1 + sn * sn * l2, sn * sn * l1 + c * c * l2,
                                           c * sn * (l1 - l2), ti.exp(2.0 * (d3 + vol / 3.0))])
                s11 = c * c * t1 + sn * sn * t2
                s22 = sn * sn * t1 + c * c * t2
                s12 = c * sn * (t1 - t2)
                s33 = t3
            pk = K * ti.log(jb)
            tau[p] = ti.Vector([s11 + pk, s22 + pk, s12, s33 + pk])
            vm[p] = ti.sqrt(1.5 * (s11 * s11 + s22 * s22 + 2.0 * s12 * s12 + s33 * s33)) / jb
            jbar[p] = jb
            if ep[p] >= prm[FAIL_EP] or ti.max(e1, e2, e3) >= prm[FAIL_STRAIN]:
                state[p] |= FAILED
                tau[p] = ti.Vector([0.0, 0.0, 0.0, 0.0])


@ti.kernel
def gather(idx: ND, x: ND, v: ND, out: ND):
    """out[k] = (x_r, x_z, v_r, v_z) of particle idx[k] (top-surface samples)."""
    for k in idx:
        p = idx[k]
        out[k] = ti.Vector([x[p][0], x[p][1], v[p][0], v[p][1]])


@ti.kernel
def set_affine_grid(gv: ND, prm: ND, ipm: ND, L: ti.types.ndarray()):
    """gv = L x_node on every node (material-point driver used by verification tests)."""
    dx = prm[DX]
    g = ipm[GOFF]
    for i, j in gv:
        xn = ti.Vector([(i - g) * dx, (j - g) * dx])
        gv[i, j] = ti.Vector([L[0, 0] * xn[0] + L[0, 1] * xn[1], L[1, 0] * xn[0] + L[1, 1] * xn[1]])
