"""BENCHMARK ONLY: a frozen copy of the coating MPM before the kernels were unified (issue 10).

Copied verbatim from commit 1573f30e0d62 (kernels/coating/mpm2d.py, mpm3d.py,
gpucav/coating/solver.py, solver3d.py; only the import lines changed), so that
`gpucav bench coating --arg legacy=tools/bench_legacy` can time the old 3D code
beside the new one in one device call.  Nothing in gpucav imports this package;
do not edit it or use it for results, and delete it once the GPU benchmark row
in the README names a commit after the unification.
"""
