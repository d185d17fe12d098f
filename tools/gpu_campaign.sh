#!/usr/bin/env bash
# One device call's campaign of named steps within a time budget (run ON the GPU machine after
# `. .gpu/install-on-device`).  Each step logs to $OUT/<name>.log (rc and seconds printed); a step is
# skipped when less than its own limit + 5 s of BUDGET is left.  Usage:
#   BUDGET=570 bash tools/gpu_campaign.sh A      (A, B, C: see the case block below)
set -u
OUT=${OUT:-/tmp/gpucav-out}; mkdir -p "$OUT"
export PYTHONUNBUFFERED=1
T0=$(date +%s); BUDGET=${BUDGET:-570}
python3 -c "import gpucav" 2>/dev/null || python3 -m pip install -q --no-deps --no-build-isolation -e . > "$OUT/pip.log" 2>&1 || tail -5 "$OUT/pip.log"
python3 -c "import gpucav.kernels" 2>/dev/null || { ln -sfn ../kernels gpucav/kernels; ln -sfn ../cases gpucav/case_files; }
echo "commit $(cat COMMIT 2>/dev/null || git rev-parse --short HEAD 2>/dev/null)"  # COMMIT: a snapshot's
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader
step() {  # step NAME LIMIT cmd...
  local name=$1 lim=$2; shift 2
  local left=$(( BUDGET - ($(date +%s) - T0) ))
  if (( left < lim + 5 )); then echo "=== $name SKIPPED (left ${left} s < ${lim} s)"; return; fi
  echo "=== $name"; local t0=$(date +%s)
  timeout "$lim" "$@" > "$OUT/$name.log" 2>&1; local rc=$?
  echo "rc=$rc $(( $(date +%s) - t0 )) s"; tail -n "${TAIL:-20}" "$OUT/$name.log" | cut -c1-300
}
G="python3 -m gpucav.cli"
PT="python3 -m pytest -q -m gpu -p no:cacheprovider -x --tb=short"
case ${1:-A} in
A)
  TAIL=14 step par_coating 200 $PT tests/test_gpu_parity_coating.py
  TAIL=6 step bench_coat_1e6 100 $G bench coating --device cuda --arg particles=1000000 --arg legacy=tools/bench_legacy --json "$OUT/bench_coating_1e6.json"
  TAIL=6 step bench_coat_1e7 160 $G bench coating --device cuda --arg particles=10000000 --arg legacy=tools/bench_legacy --json "$OUT/bench_coating_1e7.json"
  TAIL=14 step par_fluid 200 $PT tests/test_gpu_parity.py tests/test_fluid_clock.py
  ;;
B)
  TAIL=10 step bench_fluid_256 120 $G bench fluid --device cuda --arg n=256 --arg steps=20 --arg graph_steps=16 --json "$OUT/bench_fluid_256.json"
  TAIL=14 step gpu_nuclei 200 $PT tests/test_nuclei_coupled.py tests/test_nuclei_conversion.py
  TAIL=10 step bench_nuclei 200 $G bench nuclei --device cuda --arg n=256 --arg "nuclei=[10000,100000,1000000,10000000]" --json "$OUT/bench_nuclei.json"
  ;;
C)
  TAIL=14 step gpu_particles 200 $PT tests/test_particles_coupling.py tests/test_particles_oneill.py tests/test_exchange.py
  TAIL=8 step bench_particles 120 $G bench particles --device cuda --json "$OUT/bench_particles.json"
  TAIL=8 step bench_coupled 120 $G bench coupled --device cuda --json "$OUT/bench_coupled.json"
  TAIL=8 step demo 150 $G run cleaning_demo --device cuda --no-progress --out /tmp/runs/demo
  ;;
esac
echo "campaign ${1:-A} done in $(( $(date +%s) - T0 )) s"
exit 0
