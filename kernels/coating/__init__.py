"""Taichi kernels of the explicit MPM coating (installed as gpucav.kernels.coating).

``mpm``: one set of kernels for plane strain, axisymmetric r-z and the 3D
quarter domain (dimension, axisymmetry and stencil unrolling are compile-time
``ti.template()`` arguments).  Device
code only: @ti.func / @ti.kernel and the integer slot constants, no Python
state.  Importing them does not call ``ti.init`` (the solver does, through
gpucav.device.init_taichi, before it builds any array or runs a kernel).
"""
