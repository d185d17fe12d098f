"""Taichi kernels of the explicit MPM coating (installed as gpucav.kernels.coating).

``mpm2d``: plane strain and axisymmetric r-z; ``mpm3d``: the 3D quarter domain
(it shares mpm2d's parameter slots, flags and flow-stress functions).  Device
code only: @ti.func / @ti.kernel and the integer slot constants, no Python
state.  Importing them does not call ``ti.init`` (the solver does, through
gpucav.device.init_taichi, before it builds any array or runs a kernel).
"""
