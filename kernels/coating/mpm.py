"""Taichi kernels of the explicit MPM coating: one code for plane strain, r-z and 3D.

Every kernel takes the dimension ``dim`` (2 or 3) as a compile-time
``ti.template()`` argument, the particle kernels also ``axisym`` (r-z hoop terms,
2D only) and ``unroll`` (static 3^dim stencil): Taichi compiles one instance per
combination and ``ti.static`` removes the branches that do not apply, so a
feature written here (the contact wall, the initial velocity, ...) exists in every
geometry.  Axis d < dim - 1 are the lateral axes (x, and y in 3D), the last axis
is the layer normal z.  What differs by dimension is the storage of the stress
and of b_e (2D: the 4-vector (xx, zz, xz, hoop); 3D: the symmetric 3x3 matrix),
their principal frames (closed form in 2D, ``ti.svd`` in 3D), the top Nanson
vector and the pressure lookup (radial table in 2D; radial table or (x, y) map
in 3D): those live in small per-dimension ``ti.func`` helpers.

Scheme (one MPM sub-step, in the order the driver calls them):

    clear_grid -> p2g -> fold(axis 0) [-> fold_side(axis 0)] (3D: the same for axis 1)
    [-> fold(axis dim-1): substrate] -> grid_update -> g2p [-> jbar_p2g] -> stress_update

* Transfers: APIC (Jiang et al. 2015) with quadratic B-splines, forces in the
  MLS-MPM form (Hu et al. 2018): f_i = -sum_p V0_p tau_p D^-1 (x_i - x_p) w_ip,
  D^-1 = 4/dx^2; in r-z the hoop term -V0_p tau_tt w_ip / r_p is added to f_r.
  The particle affine matrix C_p is the velocity gradient used for F.  APIC
  keeps angular momentum and dissipates little (unlike PIC) without FLIP's
  ringing; quadratic splines avoid the cell-crossing noise of linear shapes.
* Kinematics: F <- (I + dt C) F; in r-z the hoop stretch F_tt = r / r0 exactly.
  The elastic left Cauchy-Green tensor b_e = F_e F_e^T is pushed forward with
  the same increment and then corrected by the material update.
* Stress: Hencky (log-strain) elasticity, tau = K ln(J_bar) I + dev tau.
  F-bar: J_bar is J smoothed through the grid, J_bar_p = sum_i w_ip
  (sum_q w_iq m_q J_q / sum_q w_iq m_q); the isochoric part comes from the
  particle's own b_e, so this is F_bar = (J_bar/J)^(1/3) F.  F-bar leaves a null mode: a
  particle J that alternates from particle to particle (a checkerboard) leaves J_bar, so the
  pressure, unchanged.  The optional blend theta (prm[FBAR_BLEND], coating.fbar_blend) uses
  ln J_used = (1 - theta) ln J_bar + theta ln J, i.e. the pressure of the energy
  (1 - theta) U(J_bar) + theta U(J): smooth modes (J = J_bar) see K as before, the
  checkerboard mode sees theta K; theta = 0 is plain F-bar (the same code path).  Johnson-Cook: J2
  radial return in principal log strains, rate term with the plastic strain
  rate, solved by a bracketed Newton; viscoelastic: one Maxwell branch,
  recursive update exact for a piecewise-linear strain history.
* Symmetry planes x = 0 (axis in r-z) and, in 3D, y = 0: the ghost node layers
  below them are folded onto their mirrors with the normal velocity odd and the
  others even; the plane's node has zero normal velocity.  A rigid substrate is
  its image the same way (bonded: v odd about z = 0), so the interpolated
  velocity vanishes exactly on the interface, not dx/2 below; slip outer sides
  (x, y = W) are mirror planes like x = 0.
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
* Kelvin bottom (spring k and dashpot c per area, per component): each bottom
  particle pushes -k A0 u_p (u_p = x_p - x0_p, its displacement at the start of
  the step) as a force and k dt A0 + c A0 as a drag coefficient, so the grid
  update v' = (m v + dt f - dt k u) / (m + dt c + dt^2 k) is the backward-Euler
  step of m dv/dt = f - c v' - k (u + dt v'): unconditionally stable, and at rest
  the bed carries exactly k u.
* Failure: a particle whose plastic strain (or largest principal log strain)
  reaches its limit is flagged FAILED; it drops out of every transfer (no mass,
  no stress) and is counted as removed material.

Every kernel takes ndarrays, so one compiled kernel serves every solver
instance; scalar parameters live in the float array ``prm`` and the int array
``ipm`` (indices below).  ``unroll`` unrolls the 3^dim stencils of P2G, G2P and
the F-bar scatter / gather (always in 2D; in 3D fast on a GPU but ~40x longer to
compile on a CPU, where they stay runtime loops).  The unrolled loops visit the
nodes in the runtime loops' order.  On an H100 (float32, 1e6 particles) the
F-bar scatter and the stress update took 0.59 / 0.37 ms as runtime loops, 0.33 /
0.18 ms unrolled, against 0.34 / 0.15 ms in the frozen pre-unification 3D code.
"""


import taichi as ti

# float parameter slots
DX, INV_DX, WIDTH, RHO, BULK, SHEAR, G0, TAU, JC_A, JC_B, JC_N, JC_C, JC_M = range(13)
T_REF, T_MELT, REF_RATE, RATE_MIN, SPEC_HEAT, BETA, FAIL_EP, FAIL_STRAIN = range(13, 21)
TAB_DR, IMP_P, IMP_S, HP, WALL_MU = range(21, 26)
SUP_KN, SUP_KT, SUP_CN, SUP_CT = range(26, 30)  # Kelvin bottom: spring [Pa/m] and dashpot [Pa s/m], normal / tangential
FBAR_BLEND = 30  # theta of the F-bar volume blend ln J_used = (1 - theta) ln J_bar + theta ln J (0: plain F-bar)
N_FLOAT = 31
# int parameter slots (NZ: nodes along z in 3D; MAP2D: 1 when the 3D top pressure comes from the (x, y) map)
GOFF, AXISYM, MODEL, FBAR, BOTTOM, SIDE, NX, NY, NTAB, SIDE_NODE, NZ, MAP2D = range(12)
N_INT = 12
# codes
ELASTIC, VISCO, JC = 0, 1, 2
B_BONDED, B_ABSORBING, B_FREE, B_SLIP, B_CONTACT, B_KELVIN = 0, 1, 2, 3, 4, 5
S_ABSORBING, S_FREE, S_SLIP = 0, 1, 2
# particle flags: TOP face, SIDEF outer side x = W, BOTTOMF bottom face, FAILED, SIDEY outer side y = W (3D)
TOP, SIDEF, BOTTOMF, FAILED, SIDEY = 1, 2, 4, 8, 16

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
def _w(wq, off, dim: ti.template()):
    """Tensor-product weight prod_d w_d(off_d), multiplied in axis order."""
    w = wq[off[0], 0]
    for d in ti.static(range(1, dim)):
        w = w * wq[off[d], d]
    return w


@ti.func
def _grid_n(ipm: ti.template(), dim: ti.template()):
    if ti.static(dim == 2):
        return ti.Vector([ipm[NX], ipm[NY]])
    else:
        return ti.Vector([ipm[NX], ipm[NY], ipm[NZ]])


@ti.func
def _node_velocity(gv: ti.template(), node, goff, bottom, side, side_node, dim: ti.template()):
    """Grid velocity, read through the mirrors: the symmetry planes x = 0 (and y = 0),
    slip outer sides (normal velocity odd, others even), and a rigid substrate z = 0
    (bonded: all components odd; slip: v_z odd)."""
    src = node
    s = ti.Vector([1.0] * dim)
    for d in ti.static(range(dim - 1)):
        if node[d] < goff:
            src[d] = 2 * goff - node[d]
            s[d] = -s[d]
        elif side == S_SLIP and node[d] > side_node:
            src[d] = 2 * side_node - node[d]
            s[d] = -s[d]
    z = dim - 1
    if node[z] < goff and (bottom == B_BONDED or bottom == B_SLIP):
        src[z] = 2 * goff - node[z]
        s[z] = -s[z]
        if bottom == B_BONDED:
            for d in ti.static(range(dim - 1)):
                s[d] = -s[d]
    return s * gv[src]


@ti.kernel
def clear_grid(gm: ND, gv: ND, gd: ND, gj: ND, dim: ti.template()):
    """Zero grid mass, momentum, dashpot coefficients and the F-bar sums."""
    for I in ti.grouped(gm):
        gm[I] = 0.0
        gv[I] = ti.Vector([0.0] * dim)
        gd[I] = ti.Vector([0.0] * dim)
        gj[I] = ti.Vector([0.0, 0.0])


@ti.func
def _tau_matrix(t, dim: ti.template()):
    """Kirchhoff stress as a dim x dim matrix (2D: in-plane block of (xx, zz, xz, hoop))."""
    if ti.static(dim == 2):
        return ti.Matrix([[t[0], t[2]], [t[2], t[1]]])
    else:
        return t


@ti.func
def _top_pressure(xp, ptab: ti.template(), pmap: ti.template(), prm: ti.template(), ipm: ti.template(),
                  dim: ti.template()):
    """Wall pressure at the particle: radial table p(r) (r = x in 2D, sqrt(x^2 + y^2) in 3D)
    or, in 3D with ipm[MAP2D], the bilinear (x, y) map (same spacing, origin on the axis)."""
    pr = 0.0
    if ti.static(dim == 2):
        s = xp[0] / prm[TAB_DR]
        k = ti.cast(ti.floor(s), ti.i32)
        if k < ipm[NTAB] - 1:
            a = s - k
            pr = (1.0 - a) * ptab[k] + a * ptab[k + 1]
    else:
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
    return pr


@ti.func
def _traction(Fp, xp, x0p, area, pr, pscale, axisym: ti.template(), dim: ti.template()):
    """-p times the Nanson vector cof(F) e_z A0 of a top particle (r-z: A0 includes the hoop
    stretch r / r0 of the face)."""
    fext = ti.Vector([0.0] * dim)
    if ti.static(dim == 2):
        a = area
        if ti.static(axisym):
            a *= xp[0] / x0p[0]
        nA = ti.Vector([-Fp[1, 0], Fp[0, 0]]) * a
        fext = -pscale * pr * nA
    else:
        nA = ti.Vector([Fp[0, 0], Fp[1, 0], Fp[2, 0]]).cross(ti.Vector([Fp[0, 1], Fp[1, 1], Fp[2, 1]]))
        fext = -pscale * pr * area * nA
    return fext


@ti.func
def _dashpot(prm: ti.template(), normal: ti.template(), vol0, area, dim: ti.template()):
    """Dashpot coefficients of a face particle with the given normal axis: rho c_p normal,
    rho c_s tangential, times its face area A0 = V0 / hp (2D: (z V0) / hp, the original order)."""
    z = ti.Vector([prm[IMP_S]] * dim)
    z[normal] = prm[IMP_P]
    if ti.static(dim == 2):
        return z * vol0 / prm[HP]
    else:
        return z * area


@ti.func
def _kelvin(prm: ti.template(), xp, x0p, area, dt, dim: ti.template()):
    """Kelvin bed of a bottom particle with face area A0: (spring force -k A0 u, drag coefficient
    (c + dt k) A0), tangential values on the lateral axes, normal on z."""
    k = ti.Vector([prm[SUP_KT]] * dim)
    c = ti.Vector([prm[SUP_CT]] * dim)
    k[dim - 1] = prm[SUP_KN]
    c[dim - 1] = prm[SUP_CN]
    return -area * k * (xp - x0p), area * (c + dt * k)


@ti.func
def _scatter_node(gm: ti.template(), gv: ti.template(), gd: ti.template(), off, wq, fx, dx, base, mp, vp,
                  affine, stress, hoop, fext, dt, dmp, damped, axisym: ti.template(), dim: ti.template()):
    """One node of the P2G stencil (APIC momentum, MLS force, hoop force, traction, dashpot)."""
    w = _w(wq, off, dim)
    dpos = (off - fx) * dx
    f = stress @ dpos
    if ti.static(axisym):
        f[0] += hoop
    node = base + off
    gv[node] += w * (mp * vp + affine @ dpos + dt * (f + fext))
    gm[node] += w * mp
    if damped:
        gd[node] += w * dmp


@ti.kernel
def p2g(x: ND, x0: ND, v: ND, C: ND, F: ND, tau: ND, vol0: ND, mass: ND, state: ND, ptab: ND, pmap: ND,
        gm: ND, gv: ND, gd: ND, prm: ND, ipm: ND, dt: float, pscale: float,
        dim: ti.template(), axisym: ti.template(), unroll: ti.template()):
    """Scatter m, m (v + C dx) + dt f_int + dt f_traction, and dashpot coefficients.

    The top pressure is pscale times the radial table ptab or (3D, ipm[MAP2D]) the map pmap.
    """
    inv_dx = prm[INV_DX]
    dx = prm[DX]
    goff = ipm[GOFF]
    for p in x:
        st = state[p]
        if st & FAILED == 0:
            xp = x[p]
            base, fx, wq = _weights(xp, inv_dx, goff)
            t4 = tau[p]
            stress = -vol0[p] * 4.0 * inv_dx * inv_dx * _tau_matrix(t4, dim)
            hoop = 0.0
            if ti.static(axisym):
                hoop = -vol0[p] * t4[3] / ti.max(xp[0], 1e-3 * dx)
            mp = mass[p]
            affine = mp * C[p]
            area = vol0[p] / prm[HP]
            fext = ti.Vector([0.0] * dim)
            if st & TOP != 0:
                pr = _top_pressure(xp, ptab, pmap, prm, ipm, dim)
                fext = _traction(F[p], xp, x0[p], area, pr, pscale, axisym, dim)
            dmp = ti.Vector([0.0] * dim)
            if ipm[SIDE] == S_ABSORBING:
                if st & SIDEF != 0:
                    dmp += _dashpot(prm, 0, vol0[p], area, dim)
                if ti.static(dim == 3):
                    if st & SIDEY != 0:
                        dmp += _dashpot(prm, 1, vol0[p], area, dim)
            if st & BOTTOMF != 0:
                if ipm[BOTTOM] == B_ABSORBING:
                    dmp += _dashpot(prm, dim - 1, vol0[p], area, dim)
                elif ipm[BOTTOM] == B_KELVIN:
                    fk, dk = _kelvin(prm, xp, x0[p], area, dt, dim)
                    fext += fk
                    dmp += dk
            vp = v[p]
            damped = dmp.norm_sqr() > 0.0  # only boundary particles pay for the dashpot atomics
            if ti.static(unroll or dim == 2):  # the runtime loop below is the 3D stencil
                for off in ti.static(ti.grouped(ti.ndrange(*((3,) * dim)))):
                    _scatter_node(gm, gv, gd, off, wq, fx, dx, base, mp, vp, affine, stress, hoop, fext, dt, dmp,
                                  damped, axisym, dim)
            else:
                for off in ti.grouped(ti.ndrange(3, 3, 3)):
                    _scatter_node(gm, gv, gd, off, wq, fx, dx, base, mp, vp, affine, stress, hoop, fext, dt, dmp,
                                  damped, axisym, dim)


@ti.func
def _fold_node(gm: ti.template(), gv: ti.template(), gd: ti.template(), node, axis: ti.template(), src_k, dst_k,
               sign):
    src = node
    dst = node
    src[axis] = src_k
    dst[axis] = dst_k
    gm[dst] += gm[src]
    gv[dst] += sign * gv[src]
    gd[dst] += gd[src]


# _CROSS_OFFLOAD: Taichi (1.7.4) runs a kernel as a serial part plus one task per top-level parallel loop;
# a local value made in the serial part and read in a loop goes through a global temporary buffer, whose
# offsets are aligned to the element size for scalars but not for vectors (offload.cpp, allocate_global:
# a TensorType is appended at the running offset).  A float64 vector placed after an odd number of 4-byte
# values therefore lands at an offset = 4 mod 8: x86 loads it, CUDA raises CUDA_ERROR_MISALIGNED_ADDRESS
# (the 2D float64 fold had its sign vector at byte 28: the failure at its launch on the H100, 8dea3e4; the
# 3D fold's sat at byte 40 by chance).  So no float vector is made before a parallel loop and used inside
# it; scalars are aligned by Taichi, and the int32 vectors here follow 4-byte values only.
# tools/coating_tmp_align.py lists every kernel's temporaries and tests/test_coating_tmp_align.py checks it.


@ti.func
def _side_sign(axis: ti.template(), dim: ti.template()):
    """Mirror of the velocity across a slip outer side: the normal component odd."""
    sign = ti.Vector([1.0] * dim)
    sign[axis] = -1.0
    return sign


@ti.func
def _fold_sign(ipm: ti.template(), axis: ti.template(), dim: ti.template()):
    """Mirror of the velocity across the plane 'axis': the normal component odd; across a
    bonded substrate (axis dim-1) every component odd."""
    sign = ti.Vector([1.0] * dim)
    sign[axis] = -1.0
    if ti.static(axis == dim - 1):
        if ipm[BOTTOM] == B_BONDED:
            sign = ti.Vector([-1.0] * dim)
    return sign


@ti.kernel
def fold(gm: ND, gv: ND, gd: ND, ipm: ND, axis: ti.template(), dim: ti.template()):
    """Fold the ghost layers below the plane 'axis' = 0 onto their mirrors.

    Axis < dim - 1: symmetry planes (normal velocity odd); axis dim - 1: rigid
    substrate (bonded: all components odd; slip: v_z odd).  Called for x, (y,) then z,
    each over the nodes not yet folded, so edge and corner ghosts count once.  With
    v_{-k} tied to the mirror value, the basis of the kept node k is N_k +/- N_{-k},
    so its mass, momentum and force receive the ghost's (signed) share.
    """
    g = ipm[GOFF]
    n = _grid_n(ipm, dim)
    lo = ti.Vector([0] * dim)
    for d in ti.static(range(axis)):
        lo[d] = g
    hi = n
    hi[axis] = 1
    # 'sign' is made inside the parallel loop, never before it (see _CROSS_OFFLOAD above)
    if ti.static(dim == 2):
        for i, j in ti.ndrange((lo[0], hi[0]), (lo[1], hi[1])):
            sign = _fold_sign(ipm, axis, dim)
            for k in ti.static(range(1, 3)):
                _fold_node(gm, gv, gd, ti.Vector([i, j]), axis, g - k, g + k, sign)
    else:
        for i, j, m in ti.ndrange((lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2])):
            sign = _fold_sign(ipm, axis, dim)
            for k in ti.static(range(1, 3)):
                _fold_node(gm, gv, gd, ti.Vector([i, j, m]), axis, g - k, g + k, sign)


@ti.kernel
def fold_side(gm: ND, gv: ND, gd: ND, ipm: ND, axis: ti.template(), dim: ti.template()):
    """Fold the ghost layers beyond a slip outer side (x or y = W) onto their mirrors."""
    sn = ipm[SIDE_NODE]
    hi = _grid_n(ipm, dim)
    hi[axis] = 1
    if ti.static(dim == 2):
        for i, j in ti.ndrange(hi[0], hi[1]):
            sign = _side_sign(axis, dim)  # inside the loop: see _CROSS_OFFLOAD
            for k in ti.static(range(1, 3)):
                _fold_node(gm, gv, gd, ti.Vector([i, j]), axis, sn + k, sn - k, sign)
    else:
        for i, j, m in ti.ndrange(hi[0], hi[1], hi[2]):
            sign = _side_sign(axis, dim)
            for k in ti.static(range(1, 3)):
                _fold_node(gm, gv, gd, ti.Vector([i, j, m]), axis, sn + k, sn - k, sign)


@ti.kernel
def grid_update(gm: ND, gv: ND, gd: ND, prm: ND, ipm: ND, dt: float, dim: ti.template()):
    """v = (m v + dt f) / (m + dt d) per component, then the boundary conditions."""
    g = ipm[GOFF]
    n = _grid_n(ipm, dim)
    z = dim - 1
    mirror_z = ipm[BOTTOM] == B_BONDED or ipm[BOTTOM] == B_SLIP
    sn = ipm[SIDE_NODE]
    slip = ipm[SIDE] == S_SLIP
    for I in ti.grouped(gm):
        m = gm[I]
        vel = ti.Vector([0.0] * dim)
        ghost = I[z] < g and mirror_z
        for d in ti.static(range(dim - 1)):
            ghost = ghost or I[d] < g or (slip and I[d] > sn)
        if m > 0.0 and not ghost:
            vel = gv[I] / (m + dt * gd[I])
            for d in ti.static(range(dim - 1)):
                if I[d] == g:
                    vel[d] = 0.0  # axis / symmetry planes
            if I[z] == g:
                if ipm[BOTTOM] == B_BONDED:
                    vel = ti.Vector([0.0] * dim)
                elif ipm[BOTTOM] == B_SLIP:
                    vel[z] = 0.0
            if slip:
                for d in ti.static(range(dim - 1)):
                    if I[d] == sn:
                        vel[d] = 0.0
            if I[z] <= g and ipm[BOTTOM] == B_CONTACT and vel[z] < 0.0:
                # one-sided rigid wall: no motion into it; Coulomb friction from the normal impulse
                if ti.static(dim == 2):
                    slide = ti.abs(vel[0]) - prm[WALL_MU] * (-vel[1])
                    vel[0] = ti.max(slide, 0.0) * (1.0 if vel[0] >= 0.0 else -1.0)
                else:
                    if prm[WALL_MU] > 0.0:
                        vt = ti.sqrt(vel[0] * vel[0] + vel[1] * vel[1])
                        if vt > 0.0:
                            scale = ti.max(vt - prm[WALL_MU] * (-vel[z]), 0.0) / vt
                            vel[0] *= scale
                            vel[1] *= scale
                vel[z] = 0.0
            edge = I[z] < 2
            for d in ti.static(range(dim)):
                edge = edge or I[d] >= n[d] - 2
            if edge:
                vel = ti.Vector([0.0] * dim)  # grid edge: keep particles inside
        gv[I] = vel


@ti.func
def _gather_node(gv: ti.template(), off, wq, fx, base, goff, ipm: ti.template(), inv_dx, vn, Cn,
                 dim: ti.template()):
    """One node of the G2P stencil: returns the updated (v, C) sums."""
    w = _w(wq, off, dim)
    dpos = off - fx
    gvel = _node_velocity(gv, base + off, goff, ipm[BOTTOM], ipm[SIDE], ipm[SIDE_NODE], dim)
    return vn + w * gvel, Cn + 4.0 * inv_dx * w * gvel.outer_product(dpos)


@ti.kernel
def g2p(x: ND, x0: ND, v: ND, C: ND, F: ND, be: ND, J: ND, state: ND, gv: ND,
        prm: ND, ipm: ND, vmax: ND, dt: float, dim: ti.template(), axisym: ti.template(), unroll: ti.template()):
    """Gather v and C = D^-1 sum w v_i dx^T; push F, b_e, x forward; track max |v|."""
    inv_dx = prm[INV_DX]
    dx = prm[DX]
    goff = ipm[GOFF]
    n = _grid_n(ipm, dim)
    for p in x:
        if state[p] & FAILED == 0:
            xp = x[p]
            base, fx, wq = _weights(xp, inv_dx, goff)
            vn = ti.Vector([0.0] * dim)
            Cn = ti.Matrix.zero(float, dim, dim)
            if ti.static(unroll or dim == 2):  # the runtime loop below is the 3D stencil
                for off in ti.static(ti.grouped(ti.ndrange(*((3,) * dim)))):
                    vn, Cn = _gather_node(gv, off, wq, fx, base, goff, ipm, inv_dx, vn, Cn, dim)
            else:
                for off in ti.grouped(ti.ndrange(3, 3, 3)):
                    vn, Cn = _gather_node(gv, off, wq, fx, base, goff, ipm, inv_dx, vn, Cn, dim)
            v[p] = vn
            C[p] = Cn
            f = ti.Matrix.identity(float, dim) + dt * Cn
            Fn = f @ F[p]
            F[p] = Fn
            xn = xp + dt * vn
            lo = (1.0 - goff) * dx
            for d in ti.static(range(dim)):
                xn[d] = ti.min(ti.max(xn[d], lo), (n[d] - goff - 3) * dx)
            jn = Fn.determinant()
            if ti.static(axisym):
                xn[0] = ti.max(xn[0], 1e-3 * dx)  # never cross the axis
                jn *= xn[0] / x0[p][0]  # hoop stretch r / r0
            x[p] = xn
            J[p] = jn
            if ti.static(dim == 2):
                ftt = 1.0
                if ti.static(axisym):
                    ftt = xn[0] / xp[0]
                b4 = be[p]
                bm = ti.Matrix([[b4[0], b4[2]], [b4[2], b4[1]]])
                bm = f @ bm @ f.transpose()
                be[p] = ti.Vector([bm[0, 0], bm[1, 1], 0.5 * (bm[0, 1] + bm[1, 0]), b4[3] * ftt * ftt])
            else:
                bm = f @ be[p] @ f.transpose()
                be[p] = 0.5 * (bm + bm.transpose())
            ti.atomic_max(vmax[0], _finite_or_inf(vn.norm()))


@ti.func
def _finite_or_inf(a):
    """a, or +inf where a is NaN or infinite.  atomic_max drops a NaN operand (x86 and CUDA max), so a NaN
    velocity never reached vmax and the driver's finiteness check missed it (fig32-blowup notes); the test is
    on the exponent bits of a's float64 value, which fast math cannot fold away as it may a != a."""
    bits = ti.bit_cast(ti.cast(a, ti.f64), ti.u64)
    out = a
    if (bits >> ti.u64(52)) & ti.u64(0x7FF) == ti.u64(0x7FF):
        out = ti.math.inf
    return out


@ti.func
def _jbar_node(gj: ti.template(), off, wq, base, mp, jp, dim: ti.template()):
    gj[base + off] += _w(wq, off, dim) * mp * ti.Vector([1.0, jp])


@ti.kernel
def jbar_p2g(x: ND, mass: ND, J: ND, state: ND, gj: ND, prm: ND, ipm: ND, dim: ti.template(),
             unroll: ti.template()):
    """Scatter (m, m J) for the F-bar average of J."""
    inv_dx = prm[INV_DX]
    goff = ipm[GOFF]
    for p in x:
        if state[p] & FAILED == 0:
            base, fx, wq = _weights(x[p], inv_dx, goff)
            if ti.static(unroll or dim == 2):  # same node order as the runtime loop below
                for off in ti.static(ti.grouped(ti.ndrange(*((3,) * dim)))):
                    _jbar_node(gj, off, wq, base, mass[p], J[p], dim)
            else:
                for off in ti.grouped(ti.ndrange(3, 3, 3)):  # a runtime loop: small body, quick to compile
                    _jbar_node(gj, off, wq, base, mass[p], J[p], dim)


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


@ti.func
def _fbar_node(gj: ti.template(), off, wq, base, dim: ti.template()):
    s = gj[base + off]
    a = 0.0
    if s[0] > 0.0:
        a = _w(wq, off, dim) * s[1] / s[0]
    return a


@ti.func
def _principal(b, dim: ti.template()):
    """Principal log strains of b_e and their frame: 2D (cos, sin) of the in-plane
    angle, the hoop axis third; 3D the orthogonal matrix from ti.svd (b_e is SPD, so
    its SVD is its eigen-decomposition, and Taichi's SVD stays orthonormal for
    repeated eigenvalues where ti.sym_eig does not, e.g. in uniaxial strain)."""
    if ti.static(dim == 2):
        mean = 0.5 * (b[0] + b[1])
        half = 0.5 * (b[0] - b[1])
        rad = ti.sqrt(half * half + b[2] * b[2])
        phi = 0.5 * ti.atan2(2.0 * b[2], b[0] - b[1])
        eps = ti.Vector([0.5 * ti.log(mean + rad), 0.5 * ti.log(mean - rad), 0.5 * ti.log(b[3])])
        return ti.Vector([ti.cos(phi), ti.sin(phi)]), eps
    else:
        Q, Sg, Vt = ti.svd(b)
        return Q, 0.5 * ti.log(ti.Vector([Sg[0, 0], Sg[1, 1], Sg[2, 2]]))


@ti.func
def _from_principal(R, lam, dim: ti.template()):
    """The stored symmetric tensor with principal values lam in the frame R (inverse of _principal)."""
    if ti.static(dim == 2):
        c = R[0]
        sn = R[1]
        return ti.Vector([c * c * lam[0] + sn * sn * lam[1], sn * sn * lam[0] + c * c * lam[1],
                          c * sn * (lam[0] - lam[1]), lam[2]])
    else:
        return R @ ti.Matrix([[lam[0], 0.0, 0.0], [0.0, lam[1], 0.0], [0.0, 0.0, lam[2]]]) @ R.transpose()


@ti.func
def _visco(p, R, dev, Cp, visc: ti.template(), prm: ti.template(), G, dt, dim: ti.template()):
    """Maxwell branch: co-rotated (Jaumann) overstress h and last deviatoric strain, recursive
    update; returns the deviatoric Kirchhoff stress in the stored layout."""
    W = 0.5 * (Cp - Cp.transpose())
    ea = ti.exp(-dt / prm[TAU])
    if ti.static(dim == 2):
        c = R[0]
        sn = R[1]
        d1 = dev[0]
        d2 = dev[1]
        d3 = dev[2]
        dm = ti.Matrix([[c * c * d1 + sn * sn * d2, c * sn * (d1 - d2)],
                        [c * sn * (d1 - d2), sn * sn * d1 + c * c * d2]])
        h4 = ti.Vector([visc[p, 0], visc[p, 1], visc[p, 2], visc[p, 3]])
        o4 = ti.Vector([visc[p, 4], visc[p, 5], visc[p, 6], visc[p, 7]])
        hm = ti.Matrix([[h4[0], h4[2]], [h4[2], h4[1]]])
        om = ti.Matrix([[o4[0], o4[2]], [o4[2], o4[1]]])
        hm += dt * (W @ hm - hm @ W)  # co-rotate the stored tensors (Jaumann)
        om += dt * (W @ om - om @ W)
        bb = (1.0 - ea) * prm[TAU] / dt
        gd2 = 2.0 * (prm[G0] - G) * bb
        hm = ea * hm + gd2 * (dm - om)
        h33 = ea * h4[3] + gd2 * (d3 - o4[3])
        for k in ti.static(range(4)):
            visc[p, k] = (hm[0, 0], hm[1, 1], 0.5 * (hm[0, 1] + hm[1, 0]), h33)[k]
            visc[p, 4 + k] = (dm[0, 0], dm[1, 1], dm[0, 1], d3)[k]
        sm = 2.0 * G * dm + hm
        return ti.Vector([sm[0, 0], sm[1, 1], 0.5 * (sm[0, 1] + sm[1, 0]), 2.0 * G * d3 + h33])
    else:
        dm = R @ ti.Matrix([[dev[0], 0.0, 0.0], [0.0, dev[1], 0.0], [0.0, 0.0, dev[2]]]) @ R.transpose()
        hm = ti.Matrix.zero(float, 3, 3)
        om = ti.Matrix.zero(float, 3, 3)
        for r, c in ti.static(ti.ndrange(3, 3)):
            hm[r, c] = visc[p, r * 3 + c]
            om[r, c] = visc[p, 9 + r * 3 + c]
        hm += dt * (W @ hm - hm @ W)
        om += dt * (W @ om - om @ W)
        hm = ea * hm + 2.0 * (prm[G0] - G) * (1.0 - ea) * prm[TAU] / dt * (dm - om)
        for r, c in ti.static(ti.ndrange(3, 3)):
            visc[p, r * 3 + c] = hm[r, c]
            visc[p, 9 + r * 3 + c] = dm[r, c]
        return 2.0 * G * dm + hm


@ti.func
def _finish(s, jb, K, dim: ti.template()):
    """Kirchhoff stress (deviator + K ln J_bar I) and von Mises Cauchy stress, stored layout."""
    pk = K * ti.log(jb)
    if ti.static(dim == 2):
        t = ti.Vector([s[0] + pk, s[1] + pk, s[2], s[3] + pk])
        vm = ti.sqrt(1.5 * (s[0] * s[0] + s[1] * s[1] + 2.0 * s[2] * s[2] + s[3] * s[3])) / jb
        return t, vm
    else:
        return s + pk * ti.Matrix.identity(float, 3), ti.sqrt(1.5 * (s * s).sum()) / jb


@ti.func
def _zero_stress(dim: ti.template()):
    if ti.static(dim == 2):
        return ti.Vector.zero(float, 4)
    else:
        return ti.Matrix.zero(float, 3, 3)


@ti.kernel
def stress_update(x: ND, C: ND, be: ND, J: ND, ep: ND, temp: ND, visc: ND, tau: ND, vm: ND, jbar: ND,
                  state: ND, gj: ND, prm: ND, ipm: ND, dt: float, dim: ti.template(), unroll: ti.template()):
    """Constitutive update on the trial b_e; writes Kirchhoff tau, von Mises stress and J_bar (with the
    blend prm[FBAR_BLEND] = theta > 0: the J the pressure used, J_bar^(1 - theta) J^theta)."""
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
                if ti.static(unroll or dim == 2):  # same node order as the runtime loop below
                    for off in ti.static(ti.grouped(ti.ndrange(*((3,) * dim)))):
                        acc += _fbar_node(gj, off, wq, base, dim)
                else:
                    for off in ti.grouped(ti.ndrange(3, 3, 3)):  # a runtime loop: small body, quick to compile
                        acc += _fbar_node(gj, off, wq, base, dim)
                jb = acc
                th = prm[FBAR_BLEND]
                if th > 0.0:  # give the particle's own J a stiffness theta K (checkerboard mode); 0: plain F-bar
                    jb = ti.exp((1.0 - th) * ti.log(acc) + th * ti.log(J[p]))
            R, eps = _principal(be[p], dim)
            vol = eps.sum()
            dev = eps - vol / 3.0
            s = _zero_stress(dim)  # deviatoric Kirchhoff stress, stored layout (every branch assigns it)
            if model == VISCO:
                s = _visco(p, R, dev, C[p], visc, prm, G, dt, dim)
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
                        be[p] = _from_principal(R, ti.exp(2.0 * (t / (2.0 * G) + vol / 3.0)), dim)
                s = _from_principal(R, t, dim)
            tn, vmp = _finish(s, jb, K, dim)
            tau[p] = tn
            vm[p] = vmp
            jbar[p] = jb
            if ep[p] >= prm[FAIL_EP] or eps.max() >= prm[FAIL_STRAIN]:
                state[p] |= FAILED
                tau[p] = _zero_stress(dim)


@ti.kernel
def gather(idx: ND, x: ND, v: ND, out: ND, dim: ti.template()):
    """out[k] = (r, z, v_r, v_z) of particle idx[k] (top-surface samples; r = x in 2D)."""
    for k in idx:
        p = idx[k]
        xp = x[p]
        if ti.static(dim == 2):
            out[k] = ti.Vector([xp[0], xp[1], v[p][0], v[p][1]])
        else:
            r = ti.sqrt(xp[0] * xp[0] + xp[1] * xp[1])
            vr = 0.0
            if r > 0.0:
                vr = (xp[0] * v[p][0] + xp[1] * v[p][1]) / r
            out[k] = ti.Vector([r, xp[2], vr, v[p][2]])


@ti.kernel
def set_affine_grid(gv: ND, prm: ND, ipm: ND, L: ti.types.ndarray(), dim: ti.template()):
    """gv = L x_node on every node (material-point driver used by verification tests)."""
    dx = prm[DX]
    g = ipm[GOFF]
    for I in ti.grouped(gv):
        xn = (I - g) * dx
        val = ti.Vector([0.0] * dim)
        for r in ti.static(range(dim)):
            acc = L[r, 0] * xn[0]
            for c in ti.static(range(1, dim)):
                acc = acc + L[r, c] * xn[c]
            val[r] = acc
        gv[I] = val
