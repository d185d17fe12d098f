"""Taichi kernels of the 3D explicit MPM coating (same scheme as mpm2d.py).

The domain is a quarter of the layer: symmetry planes x = 0 and y = 0 (the load
is centred on the z axis), outer sides x = W and y = W, substrate at z = 0.
APIC + MLS forces with quadratic B-splines, F-bar through the grid, Hencky
elasticity with Johnson-Cook J2 return or a Maxwell branch, principal frames
from ``ti.svd`` of b_e.  Ghost nodes across every symmetry plane (and a rigid
substrate) are folded onto their mirrors as in 2D.  Parameter slots, flags and
the flow-stress functions are shared with mpm2d.py.
"""
import taichi as ti

from .mpm2d import (B_ABSORBING, B_BONDED, B_SLIP, BETA, BOTTOMF, BULK, DX, FAILED, FAIL_EP, FAIL_STRAIN,
                    FBAR, G0, GOFF, HP, IMP_P, IMP_S, INV_DX, JC, MODEL, NTAB, NX, NY, RHO, S_ABSORBING,
                    S_SLIP, SHEAR, SIDE, SIDE_NODE, SIDEF, SPEC_HEAT, TAB_DR, TAU, TOP, VISCO, BOTTOM,
                    _flow_stress, _return_map)

SIDEY = 16  # particle on the outer side y = W
NZ_SLOT = 10  # ipm slot holding the node count along z (3D only)
MAP2D = 11  # ipm slot: 1 when the top pressure comes from the (x, y) map, 0 for the radial table
N_INT3 = 12
ND = ti.types.ndarray()


@ti.func
def _w3(x, inv_dx, goff):
    xg = x * inv_dx + goff
    base = ti.cast(ti.floor(xg - 0.5), ti.i32)
    fx = xg - base
    w = ti.Matrix.rows([0.5 * (1.5 - fx) ** 2, 0.75 - (fx - 1.0) ** 2, 0.5 * (fx - 0.5) ** 2])
    return base, fx, w


@ti.func
def _vel3(gv: ti.template(), i, j, k, goff, bottom, side, sn):
    """Node velocity through the mirrors x = 0, y = 0, slip sides x, y = W and a
    rigid substrate z = 0."""
    ii, jj, kk = i, j, k
    s = ti.Vector([1.0, 1.0, 1.0])
    if i < goff:
        ii = 2 * goff - i
        s[0] = -s[0]
    elif side == S_SLIP and i > sn:
        ii = 2 * sn - i
        s[0] = -s[0]
    if j < goff:
        jj = 2 * goff - j
        s[1] = -s[1]
    elif side == S_SLIP and j > sn:
        jj = 2 * sn - j
        s[1] = -s[1]
    if k < goff and (bottom == B_BONDED or bottom == B_SLIP):
        kk = 2 * goff - k
        s[2] = -s[2]
        if bottom == B_BONDED:
            s[0] = -s[0]
            s[1] = -s[1]
    return s * gv[ii, jj, kk]


@ti.func
def _scatter_node(gm: ti.template(), gv: ti.template(), gd: ti.template(), a, b, c, wq, fx, dx, base, mp, vp,
                  affine, stress, fext, dt, dmp, damped):
    """One node of the P2G stencil (APIC momentum, MLS force, traction, dashpot)."""
    w = wq[a, 0] * wq[b, 1] * wq[c, 2]
    dpos = (ti.Vector([a, b, c]) - fx) * dx
    i, j, k = base[0] + a, base[1] + b, base[2] + c
    gv[i, j, k] += w * (mp * vp + affine @ dpos + dt * (stress @ dpos + fext))
    gm[i, j, k] += w * mp
    if damped:
        gd[i, j, k] += w * dmp


@ti.func
def _gather_node(gv: ti.template(), a, b, c, wq, fx, base, goff, ipm: ti.template(), inv_dx, vn, Cn):
    """One node of the G2P stencil: returns the updated (v, C) sums."""
    w = wq[a, 0] * wq[b, 1] * wq[c, 2]
    gvel = _vel3(gv, base[0] + a, base[1] + b, base[2] + c, goff, ipm[BOTTOM], ipm[SIDE], ipm[SIDE_NODE])
    return vn + w * gvel, Cn + 4.0 * inv_dx * w * gvel.outer_product(ti.Vector([a, b, c]) - fx)


@ti.kernel
def clear_grid3(gm: ND, gv: ND, gd: ND, gj: ND):
    for i, j, k in gm:
        gm[i, j, k] = 0.0
        gv[i, j, k] = ti.Vector([0.0, 0.0, 0.0])
        gd[i, j, k] = ti.Vector([0.0, 0.0, 0.0])
        gj[i, j, k] = ti.Vector([0.0, 0.0])


@ti.kernel
def p2g3(x: ND, v: ND, C: ND, F: ND, tau: ND, vol0: ND, mass: ND, state: ND, ptab: ND, pmap: ND,
         gm: ND, gv: ND, gd: ND, prm: ND, ipm: ND, dt: float, pscale: float, unroll: ti.template()):
    """Scatter m, m (v + C dx) + dt (f_int + f_traction) and dashpot coefficients.

    ``unroll`` (compile-time) unrolls the 27-node loop: faster on a GPU, but ~40x
    longer to compile on a CPU, where the driver keeps the loop.

    The top pressure is pscale times the radial table ptab(r) or, with ipm[MAP2D],
    the bilinear (x, y) map pmap (same spacing as the table, origin on the axis).
    """
    inv_dx = prm[INV_DX]
    dx = prm[DX]
    goff = ipm[GOFF]
    for p in x:
        st = state[p]
        if st & FAILED == 0:
            xp = x[p]
            base, fx, wq = _w3(xp, inv_dx, goff)
            stress = -vol0[p] * 4.0 * inv_dx * inv_dx * tau[p]
            mp = mass[p]
            affine = mp * C[p]
            area = vol0[p] / prm[HP]
            fext = ti.Vector([0.0, 0.0, 0.0])
            if st & TOP != 0:
                Fp = F[p]
                nA = ti.Vector([Fp[0, 0], Fp[1, 0], Fp[2, 0]]).cross(ti.Vector([Fp[0, 1], Fp[1, 1], Fp[2, 1]]))
                pr = 0.0
                if ipm[MAP2D] == 1:
                    u = ti.max(xp[0], 0.0) / prm[TAB_DR]
                    w2 = ti.max(xp[1], 0.0) / prm[TAB_DR]
                    iu = ti.cast(ti.floor(u), ti.i32)
                    iw = ti.cast(ti.floor(w2), ti.i32)
                    if iu < ipm[NTAB] - 1 and iw < ipm[NTAB] - 1:
                        a = u - iu
                        b = w2 - iw
                        pr = (1.0 - a) * (1.0 - b) * pmap[iu, iw] + a * (1.0 - b) * pmap[iu + 1, iw] \
                            + (1.0 - a) * b * pmap[iu, iw + 1] + a * b * pmap[iu + 1, iw + 1]
                else:
                    s = ti.sqrt(xp[0] * xp[0] + xp[1] * xp[1]) / prm[TAB_DR]
                    kk = ti.cast(ti.floor(s), ti.i32)
                    if kk < ipm[NTAB] - 1:
                        a = s - kk
                        pr = (1.0 - a) * ptab[kk] + a * ptab[kk + 1]
                fext = -pscale * pr * area * nA
            dmp = ti.Vector([0.0, 0.0, 0.0])
            if ipm[SIDE] == S_ABSORBING:
                if st & SIDEF != 0:
                    dmp += ti.Vector([prm[IMP_P], prm[IMP_S], prm[IMP_S]]) * area
                if st & SIDEY != 0:
                    dmp += ti.Vector([prm[IMP_S], prm[IMP_P], prm[IMP_S]]) * area
            if st & BOTTOMF != 0 and ipm[BOTTOM] == B_ABSORBING:
                dmp += ti.Vector([prm[IMP_S], prm[IMP_S], prm[IMP_P]]) * area
            vp = v[p]
            damped = dmp.norm_sqr() > 0.0  # only boundary particles pay for the dashpot atomics
            if ti.static(unroll):
                for a, b, c in ti.static(ti.ndrange(3, 3, 3)):
                    _scatter_node(gm, gv, gd, a, b, c, wq, fx, dx, base, mp, vp, affine, stress, fext, dt, dmp,
                                  damped)
            else:
                for a, b, c in ti.ndrange(3, 3, 3):
                    _scatter_node(gm, gv, gd, a, b, c, wq, fx, dx, base, mp, vp, affine, stress, fext, dt, dmp,
                                  damped)


@ti.kernel
def fold3(gm: ND, gv: ND, gd: ND, ipm: ND, axis: ti.template()):
    """Fold the ghost layers below the plane 'axis' = 0 onto their mirrors.

    axis 0, 1: symmetry planes (normal velocity odd); axis 2: rigid substrate
    (bonded: all components odd; slip: v_z odd).  Called for x, then y, then z,
    each over the nodes not yet folded, so edge and corner ghosts count once.
    """
    g = ipm[GOFF]
    sign = ti.Vector([1.0, 1.0, 1.0])
    sign[axis] = -1.0
    if ti.static(axis == 2):
        if ipm[BOTTOM] == B_BONDED:
            sign = ti.Vector([-1.0, -1.0, -1.0])
    n = ti.Vector([ipm[NX], ipm[NY], ipm[NZ_SLOT]])
    lo = ti.Vector([0, 0, 0])
    if ti.static(axis >= 1):
        lo[0] = g
    if ti.static(axis >= 2):
        lo[1] = g
    hi = n
    hi[axis] = 1
    for i, j, k in ti.ndrange((lo[0], hi[0]), (lo[1], hi[1]), (0, hi[2])):
        for d in ti.static(range(1, 3)):
            src = ti.Vector([i, j, k])
            dst = ti.Vector([i, j, k])
            src[axis] = g - d
            dst[axis] = g + d
            gm[dst[0], dst[1], dst[2]] += gm[src[0], src[1], src[2]]
            gv[dst[0], dst[1], dst[2]] += sign * gv[src[0], src[1], src[2]]
            gd[dst[0], dst[1], dst[2]] += gd[src[0], src[1], src[2]]


@ti.kernel
def fold3_side(gm: ND, gv: ND, gd: ND, ipm: ND, axis: ti.template()):
    """Fold the ghost layers beyond a slip outer side (x or y = W) onto their mirrors."""
    sn = ipm[SIDE_NODE]
    sign = ti.Vector([1.0, 1.0, 1.0])
    sign[axis] = -1.0
    hi = ti.Vector([ipm[NX], ipm[NY], ipm[NZ_SLOT]])
    hi[axis] = 1
    for i, j, k in ti.ndrange(hi[0], hi[1], hi[2]):
        for d in ti.static(range(1, 3)):
            src = ti.Vector([i, j, k])
            dst = ti.Vector([i, j, k])
            src[axis] = sn + d
            dst[axis] = sn - d
            gm[dst[0], dst[1], dst[2]] += gm[src[0], src[1], src[2]]
            gv[dst[0], dst[1], dst[2]] += sign * gv[src[0], src[1], src[2]]
            gd[dst[0], dst[1], dst[2]] += gd[src[0], src[1], src[2]]


@ti.kernel
def grid_update3(gm: ND, gv: ND, gd: ND, prm: ND, ipm: ND, dt: float):
    g = ipm[GOFF]
    mirror_z = ipm[BOTTOM] == B_BONDED or ipm[BOTTOM] == B_SLIP
    for i, j, k in gm:
        m = gm[i, j, k]
        vel = ti.Vector([0.0, 0.0, 0.0])
        sn = ipm[SIDE_NODE]
        ghost_side = ipm[SIDE] == S_SLIP and (i > sn or j > sn)
        if m > 0.0 and i >= g and j >= g and not (k < g and mirror_z) and not ghost_side:
            d = gd[i, j, k]
            vel = gv[i, j, k] / (m + dt * d)
            if i == g:
                vel[0] = 0.0
            if j == g:
                vel[1] = 0.0
            if k == g:
                if ipm[BOTTOM] == B_BONDED:
                    vel = ti.Vector([0.0, 0.0, 0.0])
                elif ipm[BOTTOM] == B_SLIP:
                    vel[2] = 0.0
            if ipm[SIDE] == S_SLIP:
                if i == sn:
                    vel[0] = 0.0
                if j == sn:
                    vel[1] = 0.0
            if i >= ipm[NX] - 2 or j >= ipm[NY] - 2 or k >= ipm[NZ_SLOT] - 2 or k < 2:
                vel = ti.Vector([0.0, 0.0, 0.0])
        gv[i, j, k] = vel


@ti.kernel
def g2p3(x: ND, v: ND, C: ND, F: ND, be: ND, J: ND, state: ND, gv: ND, prm: ND, ipm: ND, vmax: ND, dt: float,
         unroll: ti.template()):
    inv_dx = prm[INV_DX]
    dx = prm[DX]
    goff = ipm[GOFF]
    for p in x:
        if state[p] & FAILED == 0:
            xp = x[p]
            base, fx, wq = _w3(xp, inv_dx, goff)
            vn = ti.Vector([0.0, 0.0, 0.0])
            Cn = ti.Matrix.zero(float, 3, 3)
            if ti.static(unroll):
                for a, b, c in ti.static(ti.ndrange(3, 3, 3)):
                    vn, Cn = _gather_node(gv, a, b, c, wq, fx, base, goff, ipm, inv_dx, vn, Cn)
            else:
                for a, b, c in ti.ndrange(3, 3, 3):
                    vn, Cn = _gather_node(gv, a, b, c, wq, fx, base, goff, ipm, inv_dx, vn, Cn)
            v[p] = vn
            C[p] = Cn
            f = ti.Matrix.identity(float, 3) + dt * Cn
            Fn = f @ F[p]
            F[p] = Fn
            J[p] = Fn.determinant()
            xn = xp + dt * vn
            lo = (1.0 - goff) * dx
            hi = ti.Vector([ipm[NX], ipm[NY], ipm[NZ_SLOT]]) - goff - 3
            for d in ti.static(range(3)):
                xn[d] = ti.min(ti.max(xn[d], lo), hi[d] * dx)
            x[p] = xn
            bm = f @ be[p] @ f.transpose()
            be[p] = 0.5 * (bm + bm.transpose())
            ti.atomic_max(vmax[0], vn.norm())


@ti.kernel
def jbar_p2g3(x: ND, mass: ND, J: ND, state: ND, gj: ND, prm: ND, ipm: ND):
    inv_dx = prm[INV_DX]
    goff = ipm[GOFF]
    for p in x:
        if state[p] & FAILED == 0:
            base, fx, wq = _w3(x[p], inv_dx, goff)
            for a, b, c in ti.ndrange(3, 3, 3):  # a runtime loop: small body, quick to compile
                w = wq[a, 0] * wq[b, 1] * wq[c, 2]
                gj[base[0] + a, base[1] + b, base[2] + c] += w * mass[p] * ti.Vector([1.0, J[p]])


@ti.kernel
def stress_update3(x: ND, C: ND, be: ND, J: ND, ep: ND, temp: ND, visc: ND, tau: ND, vm: ND, jbar: ND,
                   state: ND, gj: ND, prm: ND, ipm: ND, dt: float):
    """Hencky + (Johnson-Cook return | Maxwell branch) on the trial b_e, as in 2D."""
    inv_dx = prm[INV_DX]
    goff = ipm[GOFF]
    model = ipm[MODEL]
    K = prm[BULK]
    G = prm[SHEAR]
    for p in x:
        if state[p] & FAILED == 0:
            jb = J[p]
            if ipm[FBAR] == 1:
                base, fx, wq = _w3(x[p], inv_dx, goff)
                acc = 0.0
                for a, b, c in ti.ndrange(3, 3, 3):  # a runtime loop: small body, quick to compile
                    s = gj[base[0] + a, base[1] + b, base[2] + c]
                    if s[0] > 0.0:
                        acc += wq[a, 0] * wq[b, 1] * wq[c, 2] * s[1] / s[0]
                jb = acc
            # b_e is SPD: its SVD is its eigen-decomposition, and Taichi's SVD stays
            # orthonormal for repeated eigenvalues (ti.sym_eig does not, e.g. uniaxial strain)
            Q, Sg, Vt = ti.svd(be[p])
            lam = ti.Vector([Sg[0, 0], Sg[1, 1], Sg[2, 2]])
            eps = 0.5 * ti.log(lam)
            vol = eps.sum()
            dev = eps - vol / 3.0
            sdev = ti.Matrix.zero(float, 3, 3)
            if model == VISCO:
                dm = Q @ ti.Matrix([[dev[0], 0.0, 0.0], [0.0, dev[1], 0.0], [0.0, 0.0, dev[2]]]) @ Q.transpose()
                W = 0.5 * (C[p] - C[p].transpose())
                hm = ti.Matrix.zero(float, 3, 3)
                om = ti.Matrix.zero(float, 3, 3)
                for r, c in ti.static(ti.ndrange(3, 3)):
                    hm[r, c] = visc[p, r * 3 + c]
                    om[r, c] = visc[p, 9 + r * 3 + c]
                hm += dt * (W @ hm - hm @ W)
                om += dt * (W @ om - om @ W)
                ea = ti.exp(-dt / prm[TAU])
                hm = ea * hm + 2.0 * (prm[G0] - G) * (1.0 - ea) * prm[TAU] / dt * (dm - om)
                for r, c in ti.static(ti.ndrange(3, 3)):
                    visc[p, r * 3 + c] = hm[r, c]
                    visc[p, 9 + r * 3 + c] = dm[r, c]
                sdev = 2.0 * G * dm + hm
            else:
                t = 2.0 * G * dev
                q = ti.sqrt(1.5 * t.dot(t))
                if model == JC:
                    sy0 = _flow_stress(prm, ep[p], 0.0, temp[p])
                    if q > sy0:
                        dg = _return_map(prm, q, ep[p], temp[p], G, dt)
                        sy = _flow_stress(prm, ep[p] + dg, dg / dt, temp[p])
                        t *= 1.0 - 3.0 * G * dg / q
                        ep[p] += dg
                        temp[p] += prm[BETA] * sy * dg / (prm[RHO] * prm[SPEC_HEAT])
                        lnew = ti.exp(2.0 * (t / (2.0 * G) + vol / 3.0))
                        be[p] = Q @ ti.Matrix([[lnew[0], 0.0, 0.0], [0.0, lnew[1], 0.0],
                                               [0.0, 0.0, lnew[2]]]) @ Q.transpose()
                sdev = Q @ ti.Matrix([[t[0], 0.0, 0.0], [0.0, t[1], 0.0], [0.0, 0.0, t[2]]]) @ Q.transpose()
            pk = K * ti.log(jb)
            tau[p] = sdev + pk * ti.Matrix.identity(float, 3)
            vm[p] = ti.sqrt(1.5 * (sdev * sdev).sum()) / jb
            jbar[p] = jb
            if ep[p] >= prm[FAIL_EP] or eps.max() >= prm[FAIL_STRAIN]:
                state[p] |= FAILED
                tau[p] = ti.Matrix.zero(float, 3, 3)


@ti.kernel
def gather3(idx: ND, x: ND, v: ND, out: ND):
    """out[k] = (r, z, v_r, v_z) of particle idx[k]."""
    for k in idx:
        p = idx[k]
        xp = x[p]
        r = ti.sqrt(xp[0] * xp[0] + xp[1] * xp[1])
        vr = 0.0
        if r > 0.0:
            vr = (xp[0] * v[p][0] + xp[1] * v[p][1]) / r
        out[k] = ti.Vector([r, xp[2], vr, v[p][2]])

