#!/usr/bin/env bash
# The overlapped MPI halo exchange on one GPU (issue 19, fluid.halo_overlap, ba6e9d9 + 2f6c403; CPU-verified until this
# runs): 2 ranks sharing the card.  (1) tests/mpi_halo_check.py on CUDA ranks: the nonblocking exchange (pinned
# host buffers, async copies) leaves every padded cell as the blocking fill does, and solver steps with the
# overlap equal those without on every split path; (2) the 3D octant collapse on 1 rank and on 2 ranks with the
# overlap on and off, compared by tools/mpi_compare.py (bitwise expected, as b61c743's 2-rank runs were);
# (3) tools/mpi_overlap_bench.py: ms per step blocking vs overlapped (two ranks on one card share it, so this
# shows the host wait hidden behind the interior faces, not a multi-GPU scaling).  Run from the repository root
# on the GPU machine after `. .gpu/install-on-device`, carrying .gpu/mpi, e.g. carry
# [".gpu/install-on-device", ".gpu/mpi"], command ". .gpu/install-on-device && bash tools/mpi_overlap_gpu.sh"
# (or gpu_campaign.sh MO).  DEV=cpu: the same on CPU ranks.  CELLS (48) and BENCH_CELLS (128) per axis.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/mpi_gpu_env.sh"
CELLS=${CELLS:-48}; BENCH_CELLS=${BENCH_CELLS:-128}
echo "== mpi_halo_check on 2 $DEV ranks"
$MPIEXEC -n 2 "$PY" tests/mpi_halo_check.py "$DEV" > "$OUT/mpio_check.log" 2>&1
echo "rc=$? (0: every check held)"; grep -E "equal|DIFFERENT|Error|error" "$OUT/mpio_check.log" | tail -20
C="rayleigh_collapse_compressible_3d --set output.plots=false --set output.samples=5 --set output.checkpoints=1
   --set output.vtk_frames=0 --set fluid.axes.0.cells=$CELLS --set fluid.axes.1.cells=$CELLS
   --set fluid.axes.2.cells=$CELLS --set time.t_end=2e-8"
t0=$(date +%s.%N)
python3 -m gpucav.cli run $C --device $DEV --no-progress --out /tmp/mpio1 > "$OUT/mpio1.log" 2>&1
echo "1 rank rc=$? $(python3 -c "import time; print(f'{time.time() - $t0:.1f} s')")"
for flag in true false; do
  t0=$(date +%s.%N)
  $MPIEXEC -n 2 "$PY" -m gpucav.cli run $C --set fluid.halo_overlap=$flag --device $DEV --no-progress \
    --out /tmp/mpio2_$flag > "$OUT/mpio2_$flag.log" 2>&1
  echo "2 ranks halo_overlap=$flag rc=$? $(python3 -c "import time; print(f'{time.time() - $t0:.1f} s')")"
  python3 tools/mpi_compare.py /tmp/mpio1 /tmp/mpio2_$flag
done
echo "== mpi_overlap_bench, 2 $DEV ranks, $BENCH_CELLS^3"
$MPIEXEC -n 2 "$PY" tools/mpi_overlap_bench.py --device "$DEV" --cells "$BENCH_CELLS" --steps 10 --repeat 3 \
  > "$OUT/mpio_bench.log" 2>&1
echo "rc=$?"; grep -vE "^Warp|^Module|^ +" "$OUT/mpio_bench.log" | tail -8
