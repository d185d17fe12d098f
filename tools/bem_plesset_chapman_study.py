"""Plesset & Chapman (1971) jet-speed study with the axisymmetric BEM.

    python tools/bem_plesset_chapman_study.py GAMMA NODES [key=value ...]

e.g. ``1.5 33 bem.phi_step=0.1 bem.move_step=0.3``.  Prints the jet tip speed
(and the eq. 33 momentum averages over the reversed-curvature and the rim-closed jet volume) in units of sqrt(dp / rho) along the jet's
travel, at the hand-off point (tip 5 % of R_max from the far side) and at
impact, with the minimum bubble-wall gap.
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "cases"))

import plesset_chapman as pc  # noqa: E402

from gpucav.bem.module import BemModule  # noqa: E402


def main(argv: list[str]) -> None:
    gamma, nodes = float(argv[0]), int(argv[1])
    overrides = {"bem.standoff": gamma * pc.R0, "bem.node_count": nodes}
    overrides.update({k: float(v) for k, v in (a.split("=", 1) for a in argv[2:])})
    case = pc.make_case(**overrides).checked()
    m = BemModule(case)
    t, t0 = 0.0, time.process_time()
    while m.stop == "running" and t < case.time.t_end:
        dt = m.max_dt(t)
        m.step(t, dt)
        t += dt
    h = {k: np.asarray(v) for k, v in m.history.items()}
    u = math.sqrt((pc.P_INF - case.liquid.vapor_pressure) / case.liquid.density)
    t_r = 0.914681 * pc.R0 / u
    ho = m.handoff_state()
    print(f"gamma={gamma} nodes={nodes} stop={m.stop} steps={m.solver.steps} cpu={time.process_time() - t0:.1f}s "
          f"t_stop/t_Rayleigh={m.solver.t / t_r:.4f} min wall gap/R0={h['wall_gap'].min() / pc.R0:.4f}")
    if ho is not None:
        print(f"  hand-off: t/t_R={ho.t / t_r:.4f} tip speed={ho.jet_tip_velocity / u:.2f} sqrt(dp/rho) "
              f"(R_eq/R0={ho.R_eq / pc.R0:.3f})")
    jet = np.nonzero(h["jet_exists"] > 0)[0]
    for k in np.linspace(0, jet.size - 1, min(8, jet.size)).astype(int):
        i = jet[k]
        print(f"  t/t_R={h['t'][i] / t_r:.4f} gap/R0={h['jet_gap'][i] / pc.R0:.3f} "
              f"tip={h['jet_tip_velocity'][i] / u:.2f} v_mom={h['jet_velocity'][i] / u:.2f} "
              f"v_mom_rim={h['jet_velocity_rim'][i] / u:.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
