#!/usr/bin/env bash
# MPI nuclei on one GPU (issue 19): 2 ranks sharing the card vs 1 rank, on the MPI nuclei test case
# (tests/data/mpi_nuclei_stream.py) and a 250-nucleus cloud (bubble_cloud_collapse, 2 x 1 x 1 blocks);
# tools/mpi_compare.py prints, per case, what is bitwise equal and the largest relative difference of the rest.
# Run from the repository root on the GPU machine after `. .gpu/install-on-device`, carrying .gpu/mpi (the
# mpi4py + MPICH wheels), e.g. carry [".gpu/install-on-device", ".gpu/mpi"], command
#   ". .gpu/install-on-device && bash tools/mpi_nuclei_gpu.sh"
set -u
# the launcher set-up shared with tools/mpi_overlap_gpu.sh: MPIEXEC, PY, DEV
source "$(dirname "${BASH_SOURCE[0]}")/mpi_gpu_env.sh"
S="--set output.plots=false --set output.samples=5 --set output.checkpoints=1"
for c in "tests/data/mpi_nuclei_stream.py" "bubble_cloud_collapse --set time.t_end=5e-7"; do
  name=$(basename "${c%% *}" .py)
  t0=$(date +%s.%N)
  python3 -m gpucav.cli run $c $S --device $DEV --no-progress --out /tmp/mpin1_$name > "$OUT/mpin1_$name.log" 2>&1
  echo "1 rank  $name rc=$? $(python3 -c "import time; print(f'{time.time() - $t0:.1f} s')")"
  t0=$(date +%s.%N)
  $MPIEXEC -n 2 "$PY" -m gpucav.cli run $c $S --device $DEV --no-progress --out /tmp/mpin2_$name > "$OUT/mpin2_$name.log" 2>&1
  echo "2 ranks $name rc=$? $(python3 -c "import time; print(f'{time.time() - $t0:.1f} s')")"; tail -2 "$OUT/mpin2_$name.log"
  python3 tools/mpi_compare.py /tmp/mpin1_$name /tmp/mpin2_$name
done
