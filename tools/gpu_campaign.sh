#!/usr/bin/env bash
# One device call's campaign of named steps within a time budget (run ON the GPU machine after
# `. .gpu/install-on-device`).  Each step logs to $OUT/<name>.log (rc and seconds printed); a step is
# skipped when less than its own limit + 5 s of BUDGET is left.  Usage:
#   BUDGET=570 bash tools/gpu_campaign.sh A      (A .. Z, MO ...: see the case block below)
set -u
OUT=${OUT:-/tmp/gpucav-out}; mkdir -p "$OUT"
export PYTHONUNBUFFERED=1
T0=$(date +%s); BUDGET=${BUDGET:-570}
python3 -c "import gpucav" 2>/dev/null || python3 -m pip install -q --no-deps --no-build-isolation -e . > "$OUT/pip.log" 2>&1 || tail -5 "$OUT/pip.log"
python3 -c "import gpucav.kernels" 2>/dev/null || { ln -sfn ../kernels gpucav/kernels; ln -sfn ../cases gpucav/case_files; }
# scripts under tools/ run with their own folder first on sys.path: the checkout must be on PYTHONPATH too
# (the check above passes from the current folder even when nothing is installed)
export PYTHONPATH=$PWD${PYTHONPATH:+:$PYTHONPATH}
echo "commit $(cat COMMIT 2>/dev/null || git rev-parse --short HEAD 2>/dev/null)"  # COMMIT: a snapshot's
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader
step() {  # step NAME LIMIT cmd...
  local name=$1 lim=$2; shift 2
  local left=$(( BUDGET - ($(date +%s) - T0) ))
  if (( left < lim + 5 )); then echo "=== $name SKIPPED (left ${left} s < ${lim} s)"; return 3; fi
  echo "=== $name"; local t0=$(date +%s)
  timeout "$lim" "$@" > "$OUT/$name.log" 2>&1; local rc=$?
  # (tr: a progress bar writes '\r' without '\n', so its whole run is one line whose first 300 characters
  # are its oldest updates; split at '\r' the tail shows the latest update and the lines after it)
  echo "rc=$rc $(( $(date +%s) - t0 )) s"; tr '\r' '\n' < "$OUT/$name.log" | tail -n "${TAIL:-20}" | cut -c1-300
  return $rc  # so that `step ... && cp ...` marks a step done only when it succeeded
}
G="python3 -m gpucav.cli"
PTALL="python3 -m pytest -q -m gpu -p no:cacheprovider --tb=short -rf"  # every failure reported
PT="$PTALL --maxfail=4"  # A, B, C stop after the 4th
R13=/tmp/runs/fig13_3d24
# the gpu tests of session 10's kernels (X, XT, XR; XR leaves out test_sweep.py: its one-GPU sweep is no check of a
# kernel a long run uses, and it failed at 5e-16 on an H200 at 6091624)
S10TESTS="tests/test_fluid_step_rates.py tests/test_gpu_parity.py tests/test_relax_energy.py tests/test_nuclei_coupled.py tests/test_nuclei_conversion.py tests/test_nuclei_self_correction.py"
ARGS13="--param dim3=true --param cells_per_d=24 --param half_width=4 --param host_density=3e12 --param sigma=0.3 --param t_flow=20 --param rms_after=10 --param events_after=13 --param precision=float32 --set output.checkpoints=5"
post13() {  # after R's run: Figs. 11-12 from its checkpoints (no VTK here) and the kernel times of a late state
  [[ -f $R13/summary.json ]] || return 0
  [[ -f $R13/nuclei_checkpoints.png ]] || TAIL=3 step snap13 100 python3 tools/fig13_nuclei_snapshots.py $R13 $R13/nuclei_checkpoints.png --device cuda
  local ck; ck=$(ls $R13/checkpoints/ckpt_0004.h5 $R13/checkpoints/wall_limit.h5 2>/dev/null | head -1)
  [[ -n $ck && ! -f $R13/kprof13.log ]] && TAIL=30 step kprof13 90 python3 tools/kernel_profile.py fig13_cavitating_jet $ARGS13 --restart "$ck" --steps 10 --warm 3 && cp "$OUT/kprof13.log" $R13/kprof13.log
  return 0
}
particle_run() {  # W / WP: a bubble-particle run's name -> its case (PC) and extra parameters (PA)
  case $1 in
    fig21) PC="fig21_particle_d5" PA="" ;;
    fig23) PC="fig23_particle_d20" PA="" ;;
    fig26_s20) PC="fig26_standoff" PA="--param standoff=20e-6" ;;
    fig26_s25) PC="fig26_standoff" PA="--param standoff=25e-6" ;;
    *) echo "unknown particle run $1 (fig21, fig23, fig26_s20, fig26_s25)"; PC=""; return 1 ;;
  esac
}
case ${1:-A} in
A)
  TAIL=14 step par_coating 200 $PT tests/test_gpu_parity_coating.py
  TAIL=6 step bench_coat_1e6 100 $G bench coating --device cuda --arg particles=1000000 --arg legacy=tools/bench_legacy --json "$OUT/bench_coating_1e6.json"
  TAIL=6 step bench_coat_1e7 160 $G bench coating --device cuda --arg particles=10000000 --arg legacy=tools/bench_legacy --json "$OUT/bench_coating_1e7.json"
  TAIL=14 step par_fluid 200 $PT tests/test_gpu_parity.py tests/test_fluid_clock.py
  ;;
B)
  TAIL=10 step bench_fluid_256 120 $G bench fluid --device cuda --arg n=256 --arg steps=20 --arg graph_steps=16 --json "$OUT/bench_fluid_256.json"
  [[ -f dedupe_old_kernels/compare_kernels.py ]] && TAIL=4 step dedupe_kernels 120 python3 dedupe_old_kernels/compare_kernels.py cuda
  TAIL=14 step gpu_nuclei 200 $PT tests/test_nuclei_coupled.py tests/test_nuclei_conversion.py
  TAIL=10 step bench_nuclei 200 $G bench nuclei --device cuda --arg n=256 --arg "nuclei=[10000,100000,1000000,10000000]" --json "$OUT/bench_nuclei.json"
  ;;
C)  # carry .gpu/mpi for the MPI step
  TAIL=16 step mpi_gpu 160 bash tools/mpi_nuclei_gpu.sh
  TAIL=10 step conv_fine 150 $G run nuclei_conversion --device cuda --no-progress --out /tmp/runs/conv_fine --param dx=0.875e-6 --param cells=48 --param up=3 --param down=3
  TAIL=14 step gpu_particles 200 $PT tests/test_particles_coupling.py tests/test_particles_oneill.py tests/test_exchange.py
  TAIL=8 step bench_particles 120 $G bench particles --device cuda --json "$OUT/bench_particles.json"
  TAIL=8 step bench_coupled 120 $G bench coupled --device cuda --json "$OUT/bench_coupled.json"
  TAIL=8 step demo 150 $G run cleaning_demo --device cuda --no-progress --out /tmp/runs/demo
  ;;
E)  # the coating's CUDA failure (which kernel, legacy too?), then the re-runs of session 6's first campaigns
  CD="python3 tools/coating_cuda_diag.py"
  TAIL=3 step diag_new_rz64 60 $CD --geometry axisymmetric --precision float64
  TAIL=3 step diag_legacy_rz64 60 $CD --geometry axisymmetric --precision float64 --solver legacy
  TAIL=3 step diag_new_rz32 60 $CD --geometry axisymmetric --precision float32
  TAIL=3 step diag_new_pl64 60 $CD --geometry planar --precision float64
  TAIL=3 step diag_new_rz64_debug 90 $CD --geometry axisymmetric --precision float64 --debug
  TAIL=8 step par_coating_3d 90 $PT tests/test_gpu_parity_coating.py -k 3d
  [[ -f dedupe_old_kernels/compare_kernels.py ]] && TAIL=3 step dedupe_kernels 60 python3 dedupe_old_kernels/compare_kernels.py cuda
  PT=$PTALL
  TAIL=14 step par_fluid 200 $PT tests/test_gpu_parity.py
  [[ -d .gpu/mpi ]] || { mkdir -p .gpu; ln -sfn ../../.gpu/mpi .gpu/mpi; }
  TAIL=16 step mpi_gpu 150 bash tools/mpi_nuclei_gpu.sh
  TAIL=10 step bench_nuclei 150 $G bench nuclei --device cuda --arg n=256 --arg "nuclei=[10000,100000,1000000,10000000]" --json "$OUT/bench_nuclei.json"
  TAIL=3 step diag_new_rz64_noopt 60 $CD --geometry axisymmetric --precision float64 --init advanced_optimization=false
  TAIL=3 step diag_new_3d64 60 $CD --geometry 3d --precision float64
  ;;
F)  # session 7 first: the 2D float64 coating fix (4c97773/5b05511) and the near-nuclei deposit (f2766af) on CUDA
  CD="python3 tools/coating_cuda_diag.py"
  TAIL=3 step diag_new_pl64 60 $CD --geometry planar --precision float64
  TAIL=3 step diag_new_rz64 60 $CD --geometry axisymmetric --precision float64
  PT=$PTALL
  TAIL=14 step par_coating 200 $PT tests/test_gpu_parity_coating.py tests/test_coating_tmp_align.py tests/test_exchange.py
  TAIL=14 step gpu_nuclei 200 $PT tests/test_nuclei_coupled.py tests/test_nuclei_conversion.py tests/test_nuclei_deposit_near.py
  ;;
G)  # timings: nuclei bench and its profile, the device clock tests, the unified vs legacy coating kernels
  PT=$PTALL
  TAIL=10 step fluid_clock 120 $PT tests/test_fluid_clock.py
  TAIL=12 step bench_nuclei 280 $G bench nuclei --device cuda --arg n=256 --arg "nuclei=[10000,100000,1000000,10000000]" --json "$OUT/bench_nuclei.json"
  TAIL=30 step nuclei_prof 80 python3 tools/nuclei_overhead_profile.py --device cuda --n 256 --count 1000000 --steps 3
  CD="python3 tools/coating_cuda_diag.py --profile --geometry 3d --precision float32 --particles 1000000 --steps 20"
  TAIL=24 step prof_coat_new 45 $CD --solver new
  TAIL=24 step prof_coat_legacy 45 $CD --solver legacy
  ;;
H)  # issue 10: coating parity after the unrolled F-bar stencils (2a66bd5), the benchmark against the frozen code
  PT=$PTALL
  TAIL=14 step par_coating 220 $PT tests/test_gpu_parity_coating.py tests/test_coating_tmp_align.py
  TAIL=6 step bench_coat_1e6 100 $G bench coating --device cuda --arg particles=1000000 --arg legacy=tools/bench_legacy --json "$OUT/bench_coating_1e6.json"
  TAIL=6 step bench_coat_1e7 160 $G bench coating --device cuda --arg particles=10000000 --arg legacy=tools/bench_legacy --json "$OUT/bench_coating_1e7.json"
  TAIL=40 step fluid_diff 60 python3 tools/fluid_path_diff.py --device cuda
  TAIL=24 step prof_coat_new 45 python3 tools/coating_cuda_diag.py --profile --geometry 3d --precision float32 --particles 1000000 --steps 20 --solver new
  ;;
I)  # the fluid <-> coating exchange on CUDA (cleaning_demo included), the one-buffer paths' drift from split
  PT=$PTALL
  TAIL=14 step par_exchange 300 $PT tests/test_exchange.py
  TAIL=40 step fluid_diff 90 python3 tools/fluid_path_diff.py --device cuda
  ;;
J)  # session 7 last: the nuclei after the helper's speed-up (d12e238 and after), MPI on one GPU, the device clock
  PT=$PTALL
  TAIL=8 step gpu_nuclei 90 $PT tests/test_nuclei_coupled.py tests/test_nuclei_conversion.py tests/test_nuclei_deposit_near.py
  TAIL=12 step bench_nuclei 170 $G bench nuclei --device cuda --arg n=256 --arg "nuclei=[10000,100000,1000000,10000000]" --json "$OUT/bench_nuclei.json"
  [[ -d .gpu/mpi ]] || { mkdir -p .gpu; ln -sfn /tmp/gpucav-mpi .gpu/mpi; }
  TAIL=16 step mpi_gpu 90 bash tools/mpi_nuclei_gpu.sh
  TAIL=6 step fluid_clock 60 $PT tests/test_fluid_clock.py
  TAIL=30 step nuclei_prof 40 python3 tools/nuclei_overhead_profile.py --device cuda --n 256 --count 1000000 --steps 3
  ;;
K)  # next session first: the nuclei sample/deposit of 44533bf / 0477374 on CUDA against the CPU, then J
  PT=$PTALL
  TAIL=40 step nuclei_dev 400 python3 tools/nuclei_device_compare.py
  TAIL=8 step gpu_nuclei 90 $PT tests/test_nuclei_coupled.py tests/test_nuclei_conversion.py
  ;;
L)  # the cleaning_demo device-vs-host exchange test (cut at 200 s in F), MPI on one GPU
  PT=$PTALL
  TAIL=10 step par_exchange 330 $PT tests/test_exchange.py
  [[ -d .gpu/mpi ]] || { mkdir -p .gpu; ln -sfn /tmp/gpucav-mpi .gpu/mpi; }
  TAIL=16 step mpi_gpu 120 bash tools/mpi_nuclei_gpu.sh
  ;;
MO)  # issue 19, after ba6e9d9 + 2f6c403 (~150 s): the overlapped MPI halo exchange (fluid.halo_overlap) on one GPU, 2 ranks:
     # the exchange / solver equality check on CUDA ranks, the 3D octant 1 rank vs 2 ranks overlap on / off, the
     # blocking-vs-overlapped step times (tools/mpi_overlap_gpu.sh; carry .gpu/mpi as for C / L)
  [[ -d .gpu/mpi ]] || { mkdir -p .gpu; ln -sfn /tmp/gpucav-mpi .gpu/mpi; }
  TAIL=40 step mpi_overlap_gpu 280 bash tools/mpi_overlap_gpu.sh
  ;;
RL)  # recorded launches (kernels/launch.py LaunchCache, GPUCAV_RECORDED_LAUNCHES) on CUDA (~300 s): the gpu parity and
     # device-clock tests with them on (the default; the clock path replays them inside its CUDA graph capture) and off,
     # fig23 at 0.8 um (1.2M cells: 9.15 ms wall vs 3.60 ms device a step at 3830efd, H200) wall / device time and the
     # in-process A/B of the host step (tools/step_profile.py --recorded ab: off and on timed in turns, best on / off)
  RL23="fig23_particle_d20 --param cell=0.8e-6"
  TAIL=8 step rl_par_on 150 $PT tests/test_gpu_parity.py tests/test_fluid_clock.py tests/test_launch_cache.py tests/test_recorded_launches.py
  GPUCAV_RECORDED_LAUNCHES=0 TAIL=8 step rl_par_off 150 $PT tests/test_gpu_parity.py tests/test_fluid_clock.py
  TAIL=12 step rl_kprof_on 90 python3 tools/kernel_profile.py $RL23 --steps 20 --warm 5
  GPUCAV_RECORDED_LAUNCHES=0 TAIL=12 step rl_kprof_off 90 python3 tools/kernel_profile.py $RL23 --steps 20 --warm 5
  TAIL=30 step rl_steps_ab 120 python3 tools/step_profile.py $RL23 --device cuda --steps 100 --recorded ab --rounds 3 --top 15 --json "$OUT/rl_steps_ab.json"
  ;;
D)  # long validation runs (issues 13, 14, 17); each keeps its summary under /tmp/runs
  TAIL=10 step fig07_study 280 python3 tools/fig07_grid_study.py --cells 128 256 --device cuda --state tests/data/fig07_bem_handoff_nodes.npz --out /tmp/runs/fig07_study
  TAIL=8 step fig18_96 150 $G run fig18_bubble_pressure_field --device cuda --no-progress --out /tmp/runs/fig18_96 --param cells=96
  TAIL=8 step fig08_3d 250 $G run fig08_submerged_jet --device cuda --no-progress --set output.vtk_frames=0 --out /tmp/runs/fig08_3d --param dim3=true --param cells_per_d=24 --param precision=float32
  TAIL=8 step fig13_3d 280 $G run fig13_cavitating_jet --device cuda --no-progress --set output.vtk_frames=0 --out /tmp/runs/fig13_3d --param dim3=true --param cells_per_d=12 --param half_width=6 --param host_density=1.2e12 --param sigma=0.2
  ;;
M)  # session 8 first: the 3D jet at the issue's size (issue 13; chained by --wall-limit / --restart), the fig07
    # r-z grid study 128 / 256 / 512 (issue 17)
  WL=${WL:-220}
  TAIL=12 step fig08_3d $((WL + 60)) $G run fig08_submerged_jet --device cuda --no-progress --set output.vtk_frames=0 --out /tmp/runs/fig08_3d --wall-limit "$WL" --param dim3=true --param cells_per_d=24 --param half_width=8 --param wall_stretch=2.2 --param precision=float32 ${RESTART08:+--restart "$RESTART08"}
  TAIL=14 step fig07_study 290 python3 tools/fig07_grid_study.py --cells 128 256 512 --device cuda --state tests/data/fig07_bem_handoff_nodes.npz --out /tmp/runs/fig07_study
  ;;
N)  # the cavitating jet in 3D (issue 14) and fig18 at 96^2 (issue 17), each cut by its own wall limit
  WL=${WL:-300}
  TAIL=12 step fig13_3d $((WL + 60)) $G run fig13_cavitating_jet --device cuda --no-progress --set output.vtk_frames=0 --out /tmp/runs/fig13_3d --wall-limit "$WL" --param dim3=true --param cells_per_d=${C13:-24} --param half_width=6 --param host_density=1.2e12 --param sigma=${S13:-0.3} --param precision=float32 ${RESTART13:+--restart "$RESTART13"}
  TAIL=8 step fig18_96 170 $G run fig18_bubble_pressure_field --device cuda --no-progress --out /tmp/runs/fig18_96 --param cells=96
  ;;
O)  # session 8, after the viscous kernel fix (1da92f7): its kernel times, then the 3D jet (issue 13) chained by
    # --wall-limit; P continues it (RESTART08=/tmp/runs/fig08_3d/checkpoints/wall_limit.h5) and runs fig13 in 3D
  JET08="--param dim3=true --param cells_per_d=24 --param half_width=8 --param wall_stretch=2.2 --param precision=float32 --param t_flow=22 --param average_after=13"
  TAIL=22 step kprof08 80 python3 tools/kernel_profile.py fig08_submerged_jet $JET08
  WL=${WL:-440}
  TAIL=6 step fig08_3d $((WL + 60)) $G run fig08_submerged_jet --device cuda --no-progress --set output.vtk_frames=0 --out /tmp/runs/fig08_3d --wall-limit "$WL" $JET08 ${RESTART08:+--restart "$RESTART08"}
  ;;
P)
  WL08=${WL08:-400}
  JET08="--param dim3=true --param cells_per_d=24 --param half_width=8 --param wall_stretch=2.2 --param precision=float32 --param t_flow=22 --param average_after=13"
  [[ -n ${RESTART08:-} ]] && TAIL=12 step fig08_3d_cont $((WL08 + 60)) $G run fig08_submerged_jet --device cuda --no-progress --set output.vtk_frames=0 --out /tmp/runs/fig08_3d --wall-limit "$WL08" $JET08 --restart "$RESTART08"
  WL=${WL:-300}
  TAIL=12 step fig13_3d $((WL + 60)) $G run fig13_cavitating_jet --device cuda --no-progress --set output.vtk_frames=0 --out /tmp/runs/fig13_3d --wall-limit "$WL" --param dim3=true --param cells_per_d=24 --param half_width=4 --param host_density=3e12 --param sigma=0.3 --param t_flow=20 --param rms_after=10 --param events_after=13 --param precision=float32
  ;;
Q)  # next session first: the restructured viscous kernels (42c4ac0) timed against the old one on this card, the
    # 3D jet's kernel times, then the 3D jet at 24 cells/D chained by --wall-limit (RESTART08 continues it)
  JET08="--param dim3=true --param cells_per_d=24 --param half_width=8 --param wall_stretch=2.2 --param precision=float32 --param t_flow=22 --param average_after=13"
  TAIL=12 step visc_bench 90 python3 tools/visc_kernel_bench.py fig08_submerged_jet $JET08 --reps 20
  TAIL=22 step kprof08 80 python3 tools/kernel_profile.py fig08_submerged_jet $JET08
  WL=${WL:-330}
  TAIL=6 step fig08_3d $((WL + 60)) $G run fig08_submerged_jet --device cuda --no-progress --set output.vtk_frames=0 --out /tmp/runs/fig08_3d --wall-limit "$WL" $JET08 ${RESTART08:+--restart "$RESTART08"}
  ;;
R)  # the cavitating jet at the submerged-jet resolution (issue 14): 24 cells/D, +-4 D, 1.2e5 nuclei and the twin,
    # 100 us (~36k steps at ~27 ms on the H100).  Call 1 from t = 0 (BUDGET=590 WL=480: a fresh machine compiles
    # first, so the step keeps 90 s over its wall limit); call 2 (BUDGET=590 WL=500) with
    # RESTART13=/tmp/runs/fig13_3d24/checkpoints/wall_limit.h5 finishes it (exit code 4 = not yet: a third call
    # the same way).  Checkpoints every 16.7 us (5 + final); once the run is done (summary.json: the run step is skipped then),
    # post13 draws Figs. 11-12 from them and times the kernels of a late state, here or at the start of V
  WL=${WL:-480}
  [[ -f $R13/summary.json ]] || TAIL=12 step fig13_3d24 $((WL + 90)) $G run fig13_cavitating_jet --device cuda --no-progress --set output.vtk_frames=0 --out $R13 --wall-limit "$WL" $ARGS13 ${RESTART13:+--restart "$RESTART13"}
  post13
  ;;
S)  # session 10 first: session 9's kernels on CUDA. The viscous rewrite (0a109af..a2ca70e: flat views, 64 registers)
    # timed against the per-axis and the stored-gradient kernels on one card, the jet's kernel profile, then the
    # relaxation modes, the self-correction width-rate branch and the conversion cases compiled and tested on CUDA
  JET08="--param dim3=true --param cells_per_d=24 --param half_width=8 --param wall_stretch=2.2 --param precision=float32"
  TAIL=16 step visc_bench 240 python3 tools/visc_kernel_bench.py fig08_submerged_jet $JET08 --reps 20
  TAIL=12 step flux_bench 150 python3 tools/flux_kernel_bench.py fig08_submerged_jet $JET08 --device cuda --reps 20
  TAIL=12 step flux_bench256 150 python3 tools/flux_kernel_bench.py rayleigh_collapse_compressible_3d --set fluid.axes.0.cells=256 --set fluid.axes.1.cells=256 --set fluid.axes.2.cells=256 --set precision=float32 --device cuda --reps 20
  TAIL=22 step kprof08 150 python3 tools/kernel_profile.py fig08_submerged_jet $JET08
  TAIL=12 step cuda_relax 200 $PTALL tests/test_relax_energy.py tests/test_nuclei_self_correction.py tests/test_nuclei_conversion.py tests/test_nuclei_coupled.py
  ;;
S2)  # after S, if the budget allows: issue 12's 48^3 conversion diagnosis on CUDA (the case's options as on the CPU)
  TAIL=20 step conv48 500 python3 tools/conversion_diagnosis.py /tmp/runs/conv48 --device cuda --param dx=0.875e-6 --param cells=48 --param up=3 --param down=3
  ;;
T)  # issue 13: the 3D jet at 24 cells/D with the liquid's sound speed lowered to 500 m/s (Mach 0.2; r-z check in
    # the README), to 45 D/V0 with statistics after 36, wall probes at r = 0..7 D; ~43k steps, three calls of
    # WL ~500 s chained by RESTART08C=/tmp/runs/fig08_3d_c500/checkpoints/wall_limit.h5 (exit code 4: continue)
  PTS='[[0,0,0.0025],[0.0005,0,0.0025],[0.001,0,0.0025],[0.0015,0,0.0025],[0.002,0,0.0025],[0.0025,0,0.0025],[0.003,0,0.0025],[0.0035,0,0.0025]]'
  JET08C="--param dim3=true --param cells_per_d=24 --param half_width=8 --param wall_stretch=2.2 --param precision=float32 --param sound_speed=500 --param t_flow=${TFLOW08C:-45} --param average_after=${AVG08C:-36}"
  WL=${WL:-500}
  TAIL=6 step fig08_3d_c500 $((WL + 60)) $G run fig08_submerged_jet --device cuda --no-progress --set output.vtk_frames=0 --set "fluid.probes.points=$PTS" --out /tmp/runs/fig08_3d_c500 --wall-limit "$WL" $JET08C ${RESTART08C:+--restart "$RESTART08C"}
  ;;
V)  # issues 14 / 16 / 15, one call (BUDGET=590; steps done in an earlier V call are skipped): R's post13 if it
    # did not fit there (~150 s), the 3D cleaning demo (--param full3d=true, ~27k steps by the CPU's dt, under the
    # wall limit DWL below), the Figs. 32-35 chain at paper resolution (512^2 r-z fluid, 2.5 um MPM cells, 100 um VS layer, float64: ~5k fluid steps,
    # ~170 s; the BEM stage comes from .gpu/fig32_bem when carried, else it runs here first, ~60 s of host CPU),
    # the O'Neill sphere at 10 cells per radius at this commit (~100 s: the loads over O'Neill's)
  post13
  # session 11 (H200, 6091624): not finished within 200 s (no log line past Taichi's start): now a wall limit
  # (DWL, default 360 s) with a checkpoint, and a later V call on the same warm machine goes on from it
  # (the CPU takes 279 steps for its first 60 ns, dt 2.2e-10 s, so ~27k steps to t_end 5.8 us, not the ~11k thought)
  DCK=/tmp/runs/demo3d/checkpoints/wall_limit.h5; DWL=${DWL:-360}
  [[ -f /tmp/runs/demo3d/summary.json ]] || TAIL=40 step demo3d $((DWL + 120)) $G run cleaning_demo --device cuda --set output.vtk_frames=0 --set output.checkpoints=4 --out /tmp/runs/demo3d --param full3d=true --wall-limit "$DWL" $([[ -f $DCK ]] && echo --restart $DCK)
  [[ -f /tmp/runs/demo3d/summary.json && ! -f /tmp/runs/demo3d/slices.png ]] && TAIL=3 step demo3d_slices 60 python3 tools/checkpoint_slices.py /tmp/runs/demo3d /tmp/runs/demo3d/slices.png --device cuda
  F32=/tmp/runs/fig32_35_gpu; mkdir -p $F32
  [[ -f .gpu/fig32_bem/bem/checkpoints/final.h5 && ! -d $F32/bem ]] && cp -r .gpu/fig32_bem/bem $F32/
  # F32C: the MPM cell (10e-6 since session 11: at 2.5e-6 F-bar's unstiffened particle J let the VS layer's MPM turn
  # NaN at +3.8 us on an H200, /work/notes/fig32-blowup.md); F32T=50e-6 (or 25e-6) in a later call: the next layer (~170 s each; the tool skips a thickness whose run has a
  # summary and reuses the BEM stage; the figure then holds every finished thickness)
  TAIL=12 step fig32 240 python3 tools/fig32_35_study.py $F32 --device cuda --thickness ${F32T:-100e-6} --param cells=512 --param coating_cell=${F32C:-10e-6} --set output.vtk_frames=0
  [[ -f /tmp/runs/oneill10.log ]] || { TAIL=3 step oneill10 150 python3 -c "import sys; sys.path.insert(0, 'tests'); from test_particles_oneill import sphere_in_shear; print(sphere_in_shear(10, box_radii=20.0, device='cuda:0'))" && cp "$OUT/oneill10.log" /tmp/runs/oneill10.log; }
  ;;
VB)  # issue 16, session 13: Fig. 34 at the paper's 2.5 um MPM cells with the F-bar volume blend (2828a11,
     # coating.fbar_blend = 0.05: on the CPU at 128^2 the run that turned NaN at +3.61 us reaches +5.01 us, pit
     # 67.8 um vs 68.1 without F-bar; /work/notes/fbarstab.md; ~260 s), then the thinner layers at 10 um MPM cells
     # (50 and 25 um, ~150 s each) beside V's 100 um run; each skipped once its run has a summary
  FB=/tmp/runs/fig32_35_gpu_blend; F32=/tmp/runs/fig32_35_gpu; mkdir -p $FB $F32
  for d in $FB $F32; do [[ -f .gpu/fig32_bem/bem/checkpoints/final.h5 && ! -d $d/bem ]] && cp -r .gpu/fig32_bem/bem $d/; done
  [[ -f $FB/h100um/summary.json ]] || TAIL=12 step fig32_blend 330 python3 tools/fig32_35_study.py $FB --device cuda --thickness 100e-6 --param cells=512 --param coating_cell=2.5e-6 --set output.vtk_frames=0 --set coating.fbar_blend=0.05
  for h in 50 25; do
    [[ -f $F32/h${h}um/summary.json ]] || TAIL=12 step fig32_h$h 220 python3 tools/fig32_35_study.py $F32 --device cuda --thickness ${h}e-6 --param cells=512 --param coating_cell=10e-6 --set output.vtk_frames=0
  done
  ;;
W)  # issue 15: one bubble-particle run per call in 3D at 16 cells across the 13 um cube (cell 0.8 um, 454k-543k
    # cells, float64, 12 us: ~76k steps (12 190 at 5 um cells on the CPU, x 5 / 0.8) at ~4.5-5 ms, held by the
    # body's host-side step, 3.4 ms in `gpucav bench particles`: ~350-400 s): P=fig21 (d = 5 um),
    # P=fig23 (d = 20 um), P=fig26_s20 / fig26_s25 (d = 10 um, standoff 20 / 25 um).  WL=450 leaves it one call;
    # if it stops at the wall limit (exit 4), RESTARTP=/tmp/runs/$P/checkpoints/wall_limit.h5 continues it
  P=${P:-fig21}
  particle_run "$P"
  WL=${WL:-450}
  [[ -n $PC && ! -f /tmp/runs/$P/summary.json ]] && TAIL=40 step "$P" $((WL + 90)) $G run $PC --device cuda --no-progress --set output.vtk_frames=0 --set output.checkpoints=6 --set output.samples=${SAMPLES:-2400} --out /tmp/runs/$P --wall-limit "$WL" --param cell=0.8e-6 $PA ${RESTARTP:+--restart "$RESTARTP"}
  [[ -f /tmp/runs/$P/summary.json ]] && TAIL=3 step "${P}_slices" 90 python3 tools/checkpoint_slices.py /tmp/runs/$P /tmp/runs/$P/slices.png --device cuda
  ;;
WP)  # issue 15, all four bubble-particle runs at once on the one card (series at SAMPLES=2400, 5 ns: session 13's 240
     # samples, 50 ns, missed part of the release's first load spike; at 962dced, 454k-543k cells, one took
     # 301-307 s alone on an H100, ~4 ms a step, launch- and host-bound; since 3384716 the 60 um margins make
     # 1.18-1.35M cells, ~73-76k steps, an estimated 380-530 s alone; four processes share the GPU and the host's
     # cores), each under its own wall limit WL (default: what BUDGET leaves, less 130 s: 90 for the checkpoint
     # and the run's end after the limit, the rest for the slices); a run stopped at its wall limit (exit 4)
     # continues in a later WP call from its wall_limit.h5 on the same warm machine only (/tmp/runs goes with it)
  WL=${WL:-$(( BUDGET - ($(date +%s) - T0) - 130 ))}
  (( WL > 60 )) || { echo "WP: wall limit $WL s too short (BUDGET $BUDGET)"; WP_RUNS=none; }
  pids=()
  for P in ${WP_RUNS:-fig21 fig23 fig26_s20 fig26_s25}; do
    [[ $P == none ]] && continue
    particle_run "$P" || continue
    [[ -f /tmp/runs/$P/summary.json ]] && continue
    RK=/tmp/runs/$P/checkpoints/wall_limit.h5
    echo "=== $P (background, wall limit $WL s)"
    ( t0=$(date +%s); timeout $((WL + 90)) $G run $PC --device cuda --no-progress --set output.vtk_frames=0 \
        --set output.checkpoints=6 --set output.samples=${SAMPLES:-2400} --out /tmp/runs/$P --wall-limit "$WL" --param cell=0.8e-6 $PA \
        $([[ -f $RK ]] && echo --restart $RK) > "$OUT/$P.log" 2>&1; echo "rc=$? $(( $(date +%s) - t0 )) s" >> "$OUT/$P.log" ) &
    pids+=($!)
  done
  (( ${#pids[@]} )) && wait "${pids[@]}"
  for P in ${WP_RUNS:-fig21 fig23 fig26_s20 fig26_s25}; do
    [[ -f $OUT/$P.log ]] && { echo "--- $P"; tail -n 3 "$OUT/$P.log"; }
    [[ -f /tmp/runs/$P/summary.json && ! -f /tmp/runs/$P/slices.png ]] && TAIL=2 step "${P}_slices" 60 python3 tools/checkpoint_slices.py /tmp/runs/$P /tmp/runs/$P/slices.png --device cuda
  done
  ;;
X)  # session 11 first (~300-420 s): session 10's kernels on CUDA before any long run uses them: the block-reduced
    # rate kernels + update_stage's skipped rows (0e06659 / 39ae3e9; tools/step_kernel_bench.py, frozen b61c743 kernels:
    # bitwise or stop and rerun the long runs on a snapshot with 0e06659 reverted), the jet's kernel profile, the
    # nuclei kernels rebuilt from their cubins (tools/nuclei_kernel_bench.py), then the gpu tests of this session
  JET08="--param dim3=true --param cells_per_d=24 --param half_width=8 --param wall_stretch=2.2 --param precision=float32"
  TAIL=16 step step_bench08 200 python3 tools/step_kernel_bench.py fig08_submerged_jet $JET08 --reps 20
  TAIL=12 step step_bench97 120 python3 tools/step_kernel_bench.py rayleigh_collapse_compressible_3d --set fluid.axes.0.cells=97 --set fluid.axes.1.cells=97 --set fluid.axes.2.cells=97 --set precision=float32 --set fluid.viscous=true --set fluid.materials.0.viscosity=1e-3 --set fluid.materials.1.viscosity=1.8e-5 --reps 20
  TAIL=22 step kprof08 120 python3 tools/kernel_profile.py fig08_submerged_jet $JET08
  TAIL=16 step cuda_s10 240 $PTALL $S10TESTS tests/test_sweep.py
  TAIL=20 step nuclei_kbench 300 python3 tools/nuclei_kernel_bench.py --device cuda --n 256 --count 1000000 --reps 10 --sample-regs 0 --step-regs 0
  ;;
XT)  # the gpu tests of session 10's kernels alone (X's cuda_s10: rates, parity, relaxation, sweep, nuclei), ~150 s
  TAIL=16 step cuda_s10 240 $PTALL $S10TESTS tests/test_sweep.py
  # session 11's g2p (937dc51: a non-finite particle speed feeds vmax +inf) on CUDA: the coating parity tests and the
  # CUDA NaN-stop test (~100 s)
  TAIL=14 step par_coating 200 $PT tests/test_gpu_parity_coating.py tests/test_coating_blowup.py
  ;;
XB)  # X's and X2's timings without the tests: the fluid step kernels (jet), the nuclei kernels old vs new, issue 11's bench;
     # first (~60 s) whether sod repeats bit for bit on CUDA in one process and in a fresh one (the one-GPU sweep test)
  TAIL=30 step repeat 120 python3 tools/cuda_repeat_check.py --device cuda --cfl 0.4 0.5
  JET08="--param dim3=true --param cells_per_d=24 --param half_width=8 --param wall_stretch=2.2 --param precision=float32"
  TAIL=16 step step_bench08 200 python3 tools/step_kernel_bench.py fig08_submerged_jet $JET08 --reps 20
  TAIL=10 step bench_nuclei 280 $G bench nuclei --device cuda --arg n=256 --arg "nuclei=[10000,100000,1000000,10000000]" --json "$OUT/bench_nuclei.json"
  TAIL=20 step nuclei_kbench 300 python3 tools/nuclei_kernel_bench.py --device cuda --n 256 --count 1000000 --reps 10 --sample-regs 0 --step-regs 0
  ;;
XR)  # session 11, when the 30 min cannot hold X and R whole: the gpu tests of session 10's kernels (the block-reduced rate
     # kernels and update_stage's skipped rows among them) first, then R from t = 0 with the rest of this call as its
     # wall limit (call R next with RESTART13, as R's comment says).  A failed test skips R: no long run on a kernel
     # that failed on CUDA.
  TAIL=16 step cuda_s10 240 $PTALL $S10TESTS; TRC=$?
  WL=$(( BUDGET - ($(date +%s) - T0) - 100 ))
  (( TRC == 0 && WL > 120 )) && TAIL=12 step fig13_3d24 $((WL + 90)) $G run fig13_cavitating_jet --device cuda --no-progress --set output.vtk_frames=0 --out $R13 --wall-limit "$WL" $ARGS13
  ;;
X2)  # after X if time is left: the coupled nuclei step at 1e6 (issue 11's target: at most one fluid-only step)
  TAIL=20 step nuclei_kbench_caps 300 python3 tools/nuclei_kernel_bench.py --device cuda --n 256 --count 1000000 --reps 10
  TAIL=20 step nuclei_prof 200 python3 tools/nuclei_overhead_profile.py --device cuda --n 256 --count 1000000
  TAIL=10 step bench_nuclei 280 $G bench nuclei --device cuda --arg n=256 --arg "nuclei=[10000,100000,1000000,10000000]" --json "$OUT/bench_nuclei.json"
  ;;
Z)  # session 13 first (~420-600 s): session 12's changes on CUDA before anything else: the one-GPU sweep test
    # (failed at 5e-16 on the H200 at 6091624 and the H100 at 962dced), the coating parity + blow-up tests (fig28
    # float32 pit_radius missed by 1.8 % at 962dced; df825d2: one vmax read an advance), the coupled exchange bench
    # (issue 16: the exchange's share of a coupled step after 937dc51 / df825d2; last timed at e7500bb), then the
    # nuclei overhead profile at 1e6 (issue 11)
  # the sweep's 5e-16 (sweep16, 632ea7c): numpy's AVX-512 vs AVX2 exp/log in sod's exact cell averages, if this
  # python imports numpy before tests/conftest.py sets NPY_DISABLE_CPU_FEATURES (then conftest now warns). The
  # diagnosis holds if gpu_s12 warns "numpy was imported before tests/conftest.py" and the one-GPU check passes;
  # sweep_avx2 (the variable exported, AVX2 in every process) must pass in any case (/work/notes/sweep16.md)
  TAIL=12 step npdisp 60 bash -c "python3 -c \"import sys; print('numpy at startup:', 'numpy' in sys.modules)\"; python3 -c \"import importlib.metadata as m; print('pytest11:', sorted(e.value for e in m.entry_points(group='pytest11')))\"; python3 -m pytest -q -p no:cacheprovider tests/test_numpy_dispatch.py 2>&1 | tail -8"
  TAIL=20 step gpu_s12 300 $PTALL -W always tests/test_sweep.py tests/test_gpu_parity_coating.py tests/test_coating_blowup.py
  TAIL=6 step sweep_avx2 90 env NPY_DISABLE_CPU_FEATURES="X86_V4 AVX512_ICL AVX512_SPR" $PTALL tests/test_sweep.py -k one_gpu
  TAIL=8 step bench_coupled 120 $G bench coupled --device cuda --json "$OUT/bench_coupled.json"
  ;;
ZP)  # after Z: where fig28's float32 pit_radius goes on CUDA (par28: -1.81 % vs the golden where CPU float32 round-off
     # gives +0.45..+0.52 %; tools/fig28_precision_probe.py: nofm = Taichi fast math off, oldg2p = g2p as before
     # 937dc51; reading guide in /work/notes/par28.md), then where the 1e6 nuclei's 20.2 ms (962dced) go now
  TAIL=30 step fig28_probe 330 python3 tools/fig28_precision_probe.py cuda:float32 cuda:float32 cuda:float32:nofm cuda:float32:oldg2p cuda:float64 cpu:float32 --json "$OUT/fig28_probe.json"
  # the coating kernels changed since their 6947d83 timing (g2p's finiteness test 937dc51, stress_update's blend
  # branch 2828a11, off by default): the unified solver against the frozen legacy one at 1e6 particles
  TAIL=8 step bench_coating 150 $G bench coating --device cuda --arg particles=1000000 --arg legacy=tools/bench_legacy --json "$OUT/bench_coating.json"
  TAIL=20 step nuclei_prof 200 python3 tools/nuclei_overhead_profile.py --device cuda --n 256 --count 1000000
  ;;
NK)  # issue 11 (~130 s on an H200 at 3830efd): 74dfd72's near-cell source kernel on CUDA (its step-rate twin removed since, no gain): A/B against the
    # full-grid kernels on one state (bytes compared: the CUDA build's exactness; tests/test_nuclei_sources_near.py is CPU-only), the coupled nuclei gpu tests, then
    # the 1e4 / 1e6 bench with the near kernels and without (the same call, the same card)
  TAIL=30 step nuclei_ab 200 python3 tools/nuclei_overhead_profile.py --device cuda --n 256 --count 1000000 --steps 3 --ab 20 --json "$OUT/nuclei_ab.json"
  TAIL=12 step cuda_nuclei 200 $PTALL tests/test_nuclei_coupled.py
  TAIL=10 step bench_nuclei_near 150 $G bench nuclei --device cuda --arg n=256 --arg "nuclei=[10000,1000000]" --json "$OUT/bench_nuclei_near.json"
  TAIL=10 step bench_nuclei_full 150 $G bench nuclei --device cuda --arg n=256 --arg "nuclei=[10000,1000000]" --arg near_kernels=false --json "$OUT/bench_nuclei_full.json"
  ;;
Z2)  # after Z: issue 11's whole nuclei table (at 962dced only 1e4 and 1e6 fitted) and the old-vs-new nuclei kernels
  TAIL=10 step bench_nuclei 280 $G bench nuclei --device cuda --arg n=256 --arg "nuclei=[10000,100000,1000000,10000000]" --json "$OUT/bench_nuclei.json"
  TAIL=20 step nuclei_kbench 300 python3 tools/nuclei_kernel_bench.py --device cuda --n 256 --count 1000000 --reps 10 --sample-regs 0 --step-regs 0
  ;;
Y)  # issue 13 (two calls, ~750-850 s): the 3D jet spun up at 12 cells/D to 60 D/V0 and finished at 24 cells/D to 95
    # (statistics after 83; tools/jet_spinup.sh, resumable: call Y again on the same warm machine after exit 4), then
    # the 3D free jet at 24 cells/D (standoff 14 D, +-4 D, c = 500, 50 D/V0, statistics after 30: ~36k steps of
    # ~10 ms, ~360 s) for the centreline decay B and spreading S over x/D = 8-12
  SPIN_RC=0
  [[ -f /tmp/runs/fig08_fine24/summary.json ]] || { T_END=${T_END:-95} AVG=${AVG:-83} BUDGET=$(( BUDGET - ($(date +%s) - T0) - 10 )) OUT=/tmp/runs GPUCAV="$G" bash tools/jet_spinup.sh > "$OUT/jet_spinup.log" 2>&1; SPIN_RC=$?; echo "jet_spinup rc=$SPIN_RC"; tail -n 8 "$OUT/jet_spinup.log"; }
  WL=${WL:-420}
  [[ -f /tmp/runs/fig08_fine24/summary.json && ! -f /tmp/runs/fig08_free3d/summary.json ]] && TAIL=30 step fig08_free3d $((WL + 60)) $G run fig08_submerged_jet --device cuda --no-progress --set output.vtk_frames=0 --out /tmp/runs/fig08_free3d --wall-limit "$WL" --param dim3=true --param free=true --param standoff=14 --param half_width=4 --param cells_per_d=24 --param precision=float32 --param sound_speed=500 --param t_flow=50 --param average_after=30 ${RESTARTF3:+--restart "$RESTARTF3"}
  ;;
esac
# every log and run summary in one file (the device returns at most 8 files)
(cd /tmp && tar -czf "$OUT/camp_${1:-A}.tgz" $(cd /tmp; ls -d runs/*/summary.json runs/*/headline.json runs/*/case.json runs/fig07_study/*.json runs/fig07_study/wall_load_512.h5 runs/*/*.png runs/fig08_3d/series.h5 runs/fig08_3d_c500/series.h5 runs/fig08_spin12/series.h5 runs/fig08_fine24/series.h5 runs/fig08_free3d/series.h5 runs/fig13_3d/series.h5 runs/fig13_3d/wall_events.h5 runs/fig13_3d24/series.h5 runs/fig13_3d24/wall_events.h5 runs/fig32_35_gpu*/*.png runs/fig32_35_gpu*/h*/summary.json runs/fig32_35_gpu*/h*/*.png runs/fig32_35_gpu*/h*/series.h5 runs/*/report.md runs/fig13_3d24/kprof13.log runs/oneill10.log runs/fig2[136]*/series.h5 runs/demo3d/series.h5 2>/dev/null) -C "$OUT" $(cd "$OUT"; ls *.log *.json 2>/dev/null)) 2>/dev/null
echo "campaign ${1:-A} done in $(( $(date +%s) - T0 )) s"
exit 0
