"""Worker processes for sweeps: a spawn-context ProcessPoolExecutor whose workers each get their own
``CUDA_VISIBLE_DEVICES``.

Standard library only, so that a worker (and the tests that inspect one) starts without importing Warp
or Taichi; the worker initializer sets the variable before anything in the worker initialises CUDA
(importing Warp or Taichi does not; ``wp.init()`` / ``ti.init()`` do).
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import time
from pathlib import Path


def worker_slots(workers: int, gpus: list[str]) -> list[str | None]:
    """What each worker sets CUDA_VISIBLE_DEVICES to: the GPUs round-robin; None (left as it is) without GPUs."""
    return [gpus[i % len(gpus)] if gpus else None for i in range(workers)]


def _init_worker(slots) -> None:
    """Worker initializer: take one slot, set CUDA_VISIBLE_DEVICES before any CUDA initialisation."""
    gpu = slots.get()
    if gpu is not None:
        os.environ["CUDA_VISIBLE_DEVICES"] = gpu


def worker_pool(workers: int, gpus: list[str]) -> cf.ProcessPoolExecutor:
    """A spawn-context pool of ``workers`` processes; worker k sees CUDA_VISIBLE_DEVICES =
    ``worker_slots(workers, gpus)[k]`` (each initializer takes one slot from a queue holding exactly one per
    worker; the pool replaces no worker, so every slot is taken once)."""
    ctx = mp.get_context("spawn")
    slots = ctx.Queue()
    for s in worker_slots(workers, gpus):
        slots.put(s)
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker,
                                  initargs=(slots,))


def worker_environment(checkin_dir: str | None = None, n: int = 0, timeout: float = 60.0) -> dict:
    """What a worker sees: its pid and CUDA_VISIBLE_DEVICES.  With ``checkin_dir``, wait until ``n``
    different workers have checked in there, so that n such tasks land on n workers (for the tests)."""
    pid = os.getpid()
    if checkin_dir:
        Path(checkin_dir, str(pid)).touch()
        t0 = time.monotonic()
        while len(list(Path(checkin_dir).iterdir())) < n and time.monotonic() - t0 < timeout:
            time.sleep(0.02)
    return {"pid": pid, "CUDA_VISIBLE_DEVICES": os.environ.get("CUDA_VISIBLE_DEVICES")}
