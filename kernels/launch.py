"""Launch shapes shared by the kernel packages (no kernels here)."""

import warp as wp

REDUCE_BLOCK = 256  # threads per block of the block-reduced maxima (Warp's default block_dim: no extra build)


def reduce_launch(shape, device) -> tuple[tuple[int, int], int | None, list[int]]:
    """(launch dim, block_dim, [ni, nj, ncell]) of a block-reduced kernel over cells of ``shape`` (nk, nj, ni), i
    fastest: blocks of REDUCE_BLOCK threads on CUDA; on the CPU, where Warp's tiles are one thread wide, blocks of
    one and block_dim None (the module's default: no second CPU build).  Used by the fluid's max_signal_rate /
    max_viscous_rate and the nuclei's field_step_rates_near."""
    nk, nj, ni = shape
    ncell = nk * nj * ni
    if wp.get_device(device).is_cuda:
        return ((ncell + REDUCE_BLOCK - 1) // REDUCE_BLOCK, REDUCE_BLOCK), REDUCE_BLOCK, [ni, nj, ncell]
    return (ncell, 1), None, [ni, nj, ncell]
