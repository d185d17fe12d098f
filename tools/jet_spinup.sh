#!/usr/bin/env bash
# The 3D submerged jet (fig08_submerged_jet) spun up on a coarse grid and finished on the fine one
# (`gpucav run --init-from`, gpucav/fluid/prolong.py): ordinary LES practice (coarse-grid spin-up), to be stated
# as such with the results.  Resumable: call it again with the same settings (in the next device call, while
# the machine and its $OUT are still there) and it goes on where it stopped:
#   1. coarse run 0 -> T_SPIN D/V0 at COARSE cells/D (skipped when its final checkpoint exists);
#   2. fine run T_SPIN -> T_END D/V0 at FINE cells/D from the coarse final checkpoint, statistics after AVG;
#      stopped by --wall-limit so that the call ends within BUDGET seconds (exit 4), then continued by --restart.
# Exit: 0 finished (the fine run's summary.json exists), 4 stopped at the wall limit (call again), else the
# failing step's code.  Both runs get the nozzle theta TH (D/8: the case's own 3 cells at 24 cells/D), so that
# the nozzle's face velocity does not jump at the switch (a water-hammer pulse, gpucav/fluid/prolong.py).
#
# Device (one H100): tools/jet_spinup.sh            (defaults below; ~650-800 s of device time in all)
# CPU check:         DEVICE=cpu COARSE=4 FINE=8 HALF=3 T_SPIN=2 T_END=2.4 AVG=2.2 OUT=/tmp/spin_chk tools/jet_spinup.sh
set -u
DEVICE=${DEVICE:-cuda}
COARSE=${COARSE:-12}          # cells per D of the spin-up
FINE=${FINE:-24}              # cells per D of the measured run
HALF=${HALF:-8}               # half width of the domain [D]
T_SPIN=${T_SPIN:-60}          # end of the spin-up [D/V0]
T_END=${T_END:-90}            # end of the fine run [D/V0]
AVG=${AVG:-78}                # statistics after this time [D/V0]
SOUND=${SOUND:-500}           # liquid sound speed [m/s]
TH=${TH:-6.25e-05}            # nozzle momentum thickness of both runs [m] (D/8)
SAMPLES=${SAMPLES:-240}       # output samples over [0, T_END] of the fine run
BUDGET=${BUDGET:-560}         # seconds this call may take (the device allows 600 per command)
MARGIN=${MARGIN:-70}          # seconds kept for start-up, interpolation and the final checkpoint
OUT=${OUT:-/tmp/runs}
GPUCAV=${GPUCAV:-gpucav}   # a command, split into words (e.g. "python3 -m gpucav.cli")

# wall probes at r = 0, 1, ..., 7 D along +x (the case's stop at 4 D), so that tools/jet_wall_front.py shows the
# front and the windowed mean wall shear out to the 7 D of the Glauert fit (D = 0.5 mm, wall at 5 D = 2.5 mm)
probes="fluid.probes.points=[$(for r in 0 1 2 3 4 5 6 7; do printf '[%s,0,0.0025]' "$(awk "BEGIN{print $r * 0.0005}")"; \
  [ "$r" -lt 7 ] && printf ','; done)]"
common=(--device "$DEVICE" --param dim3=true --param half_width="$HALF" --param wall_stretch=2.2
        --param precision=float32 --param sound_speed="$SOUND" --set output.vtk_frames=0 --set "$probes" --no-progress)
coarse_dir="$OUT/fig08_spin$COARSE"
fine_dir="$OUT/fig08_fine$FINE"
mkdir -p "$OUT"

if [ ! -f "$coarse_dir/checkpoints/final.h5" ]; then
  # stopped by the call's wall limit too (exit 4: call again, it goes on by --restart instead of from t = 0)
  limit1=$(( BUDGET - SECONDS - MARGIN ))
  if [ "$limit1" -lt 30 ]; then
    echo "[jet_spinup] only $limit1 s left in this call's budget: call again for step 1"; exit 4
  fi
  coarse=("${common[@]}" --param cells_per_d="$COARSE" --param t_flow="$T_SPIN"
          --param average_after="$(awk "BEGIN{print $T_SPIN - 1}")" --set fluid.boundaries.nozzle.theta="$TH"
          --out "$coarse_dir" --wall-limit "$limit1")
  if [ -f "$coarse_dir/checkpoints/wall_limit.h5" ]; then
    echo "[jet_spinup] step 1 (continued): --restart, wall limit $limit1 s"
    $GPUCAV run fig08_submerged_jet "${coarse[@]}" --restart "$coarse_dir/checkpoints/wall_limit.h5"
  else
    echo "[jet_spinup] step 1: $COARSE cells/D, 0 -> $T_SPIN D/V0 into $coarse_dir, wall limit $limit1 s"
    $GPUCAV run fig08_submerged_jet "${coarse[@]}"
  fi
  rc=$?
  if [ "$rc" -eq 4 ]; then echo "[jet_spinup] step 1 stopped at the wall limit after $SECONDS s: call again"; exit 4; fi
  if [ "$rc" -ne 0 ]; then echo "[jet_spinup] step 1 failed (exit $rc)"; exit $rc; fi
  echo "[jet_spinup] step 1 done after $SECONDS s"
fi

if [ -f "$fine_dir/summary.json" ]; then
  echo "[jet_spinup] already finished: $fine_dir"; exit 0
fi
limit=$(( BUDGET - SECONDS - MARGIN ))
if [ "$limit" -lt 30 ]; then
  echo "[jet_spinup] only $limit s left in this call's budget: call again for step 2"; exit 4
fi
fine=("${common[@]}" --param cells_per_d="$FINE" --param t_flow="$T_END" --param average_after="$AVG"
      --set fluid.boundaries.nozzle.theta="$TH" --set output.samples="$SAMPLES" --out "$fine_dir" --wall-limit "$limit")
if [ -f "$fine_dir/checkpoints/wall_limit.h5" ]; then
  echo "[jet_spinup] step 2 (continued): --restart, wall limit $limit s"
  $GPUCAV run fig08_submerged_jet "${fine[@]}" --restart "$fine_dir/checkpoints/wall_limit.h5"
else
  echo "[jet_spinup] step 2: $FINE cells/D, $T_SPIN -> $T_END D/V0 from $coarse_dir, wall limit $limit s"
  $GPUCAV run fig08_submerged_jet "${fine[@]}" --init-from "$coarse_dir/checkpoints/final.h5"
fi
rc=$?
echo "[jet_spinup] step 2 exit $rc after $SECONDS s"
exit $rc
