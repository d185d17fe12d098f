#!/usr/bin/env bash
# One GPU call's worth of work (run ON the device machine after `. .gpu/install-on-device`):
# installs gpucav (--no-deps), prints the device, then runs what the variables ask for, each step
# logged into $OUT/<step>.log with its exit code and time:
#   BENCH="fluid coating nuclei"   benchmarks (args: FLUID_N, COATING_N, NUCLEI_N, NUCLEI_COUNTS)
#   GPU_TESTS=1 | "tests/x.py ..." pytest -m gpu over tests/ (1) or the named files
#   SMOKE="case1 case2"            `gpucav run CASE --device cuda` (SMOKE_ARGS appended)
#   LIMIT=240                      per-step timeout [s]
# Usage: BENCH="fluid nuclei" GPU_TESTS=1 bash tools/gpu_session.sh
set -u
OUT=${OUT:-/tmp/gpucav-out}; mkdir -p "$OUT"
export PYTHONUNBUFFERED=1
python3 -m pip install -q --no-deps --no-build-isolation -e . > "$OUT/pip.log" 2>&1 || cat "$OUT/pip.log"
git rev-parse --short HEAD 2>/dev/null | tee "$OUT/commit.txt"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/gpu.txt"
python3 -m gpucav.cli info 2>&1 | tee "$OUT/info.txt"
step() { local name=$1; shift; echo "=== $name"; local t0=$(date +%s); timeout "${LIMIT:-240}" "$@" > "$OUT/$name.log" 2>&1; echo "rc=$? $(( $(date +%s) - t0 )) s"; tail -n "${TAIL:-25}" "$OUT/$name.log"; }
if [[ -n "${GPU_TESTS:-}" ]]; then
  files=$([[ "$GPU_TESTS" == 1 ]] && echo tests || echo "$GPU_TESTS")
  TAIL=40 step gpu_tests python3 -m pytest -q -m gpu -p no:cacheprovider $files
fi
for b in ${BENCH:-}; do
  case $b in
    fluid) step bench_fluid python3 -m gpucav.cli bench fluid --device cuda --arg n=${FLUID_N:-256} --json "$OUT/bench_fluid.json" ;;
    coating) step bench_coating python3 -m gpucav.cli bench coating --device cuda --arg particles=${COATING_N:-1000000} --json "$OUT/bench_coating.json" ;;
    nuclei) step bench_nuclei python3 -m gpucav.cli bench nuclei --device cuda --arg n=${NUCLEI_N:-256} --arg "nuclei=${NUCLEI_COUNTS:-[10000,100000,1000000,10000000]}" --json "$OUT/bench_nuclei.json" ;;
    *) echo "unknown bench $b" ;;
  esac
done
for c in ${SMOKE:-}; do TAIL=12 step "run_$c" python3 -m gpucav.cli run "$c" --device cuda --no-progress --out "/tmp/runs/$c" ${SMOKE_ARGS:-}; done
exit 0
