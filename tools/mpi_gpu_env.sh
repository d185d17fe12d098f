# Sourced by tools/mpi_nuclei_gpu.sh and tools/mpi_overlap_gpu.sh (from the repository root on the GPU machine,
# after `. .gpu/install-on-device`, with .gpu/mpi carried): installs mpi4py + MPICH from .gpu/mpi when missing,
# puts the checkout on PYTHONPATH and sets MPIEXEC (the launcher to use, with its options), PY (this
# interpreter's absolute path, for the ranks) and DEV (cuda unless set; DEV=cpu: CPU ranks).
OUT=${OUT:-/tmp/gpucav-out}
mkdir -p "$OUT"
python3 -c "import mpi4py" 2>/dev/null || python3 -m pip install -q --no-deps .gpu/mpi/*.whl > "$OUT/mpi_pip.log" 2>&1 \
  || tail -3 "$OUT/mpi_pip.log"
export PYTHONPATH=$PWD:${PYTHONPATH:-} MPIR_CVAR_CH4_PROGRESS_THROTTLE=1
python3 -c "import gpucav.kernels" 2>/dev/null || { ln -sfn ../kernels gpucav/kernels; ln -sfn ../cases gpucav/case_files; }
DEV=${DEV:-cuda}  # DEV=cpu: the same comparison on CPU ranks
# the MPICH wheel's launcher (hydra, in pip's scripts folder or beside the interpreter) before any other: the
# H100/H200 machines' system mpiexec is Open MPI's, which refuses root and would start singleton ranks of the
# MPICH-linked mpi4py
MPIEXEC=$(python3 - <<'PY'
import os, shutil, subprocess, sys, sysconfig
cands = [os.path.join(d, "mpiexec") for d in (sysconfig.get_path("scripts"), os.path.dirname(sys.executable),
                                             os.path.expanduser("~/.local/bin"), "/usr/local/bin")]
cands.append(shutil.which("mpiexec") or "mpiexec")
for c in cands:
    try:
        v = subprocess.run([c, "--version"], capture_output=True, text=True, timeout=20).stdout
    except (OSError, subprocess.TimeoutExpired):
        continue
    if "HYDRA" in v.upper():
        print(c)
        break
else:
    print(cands[-1])
PY
)
echo "mpiexec: $MPIEXEC ($($MPIEXEC --version 2>&1 | head -1))"
# no hydra found: the machine's own mpi4py and mpiexec are Open MPI's (session 7, H100: mpi4py imported from the
# system, so the wheels were not installed); Open MPI refuses root unless told, so tell it (these are throw-away
# device machines) and let two ranks share the cores
# Open MPI's ranks did not find numpy with a bare `python3` (session 7, H100: another interpreter on the ranks'
# PATH), so the ranks get this interpreter's absolute path and Open MPI forwards the environment that matters
PY=$(python3 -c "import sys; print(sys.executable)")
if ! $MPIEXEC --version 2>&1 | grep -qi hydra; then
  # containers often forbid the ptrace-based single-copy shared memory of Open MPI 4's vader transport
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
  fwd=""; for v in PATH PYTHONPATH LD_LIBRARY_PATH PYTHONUNBUFFERED; do [[ -n ${!v:-} ]] && fwd="$fwd -x $v"; done
  MPIEXEC="$MPIEXEC --oversubscribe$fwd"
fi
python3 -c "from mpi4py import MPI; print('mpi4py', MPI.Get_library_version().splitlines()[0])" 2>&1 | tail -1
