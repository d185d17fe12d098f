"""Device kernels only, no Python state (installed as gpucav.kernels): fluid/ and bem/ in Warp
(@wp.func / @wp.kernel), coating/ in Taichi (@ti.func / @ti.kernel)."""
