"""tools/nuclei_kernel_bench.py on the CPU at a small size: the rewritten nuclei kernels (kernels/nuclei: sample,
step_nuclei and step_nuclei_sorted in the order of
the last step's sub-step counts, deposit_rows, deposit_gather_near) give bit for bit the outputs of the frozen pre-rewrite copies
(tools/nuclei_stored_kernel.py) on the bench's state after two coupled steps (the tool exits 1 on any differing
output array, or when every output of a kernel is zero).  Two set-ups: the bench's (kernel width 1, stencil
half-width 3: the sample's x weights in its local vector) and kernel width 2.5 with max_stencil 8 (half-width 8 >
FASTX = 6: the per-cell x weights, and stencils that fold at the faces of the 16^3 grid).  Slow: it builds the
frozen module too (~20 s compile on 2 cores, then a few seconds)."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))


@pytest.mark.slow
@pytest.mark.parametrize("extra", [[], ["--kernel-width", "2.5", "--max-stencil", "8"]], ids=["bench", "wide"])
def test_new_nuclei_kernels_bitwise_equal_the_frozen_ones(extra, capsys):
    import nuclei_kernel_bench

    rc = nuclei_kernel_bench.main(["--device", "cpu", "--n", "16", "--count", "300", "--reps", "1"] + extra)
    out = capsys.readouterr().out
    assert rc == 0, out
    for kernel in ("sample", "step", "rows", "gather"):
        lines = [x for x in out.splitlines() if x.strip().startswith(kernel + " ")]
        assert len(lines) == (2 if kernel == "step" else 1), out  # step: new and new_sorted
        for line in lines:
            assert "bitwise equal" in line, line
    if extra:
        assert "reach 8" in out, out  # the wide set-up really has stencils wider than FASTX
