"""Arrest benchmark (not a test): simulated and wall time from a move of eps0 (or a fresh
start) to the live session's "arrested", in a scripted session (``live/scripted.py``: the
session's own chunks and trackers, no socket, no pacing).

    .venv/bin/python benchmarks/bench_arrest.py [--L 200] [--eps0 0.03,0.04]
        [--from-eps0 0.1] [--accuracy preview] [--max-relaxation-times 1.5]

``--from-eps0 0``: a fresh start at each eps0 (the homogeneous start) instead of a move
from a crack that ran 2 L at ``--from-eps0``.  Prints one row per eps0: G/G_lb, the rule
that held, its time, the simulated time run (in τ = η/E: to the stop, or to the cap
while still running) and its wall seconds.
"""

from __future__ import annotations

import argparse
import os
import time

from crackscope.live.scripted import ScriptedSession
from crackscope.steady import limits


def time_to_arrest(L: float, eps0: float, from_eps0: float, accuracy: str, limit: float):
    run = ScriptedSession()
    first = from_eps0 if from_eps0 > 0 else eps0
    run.control(type="start", params={"L": L, "W": 8 * L, "a0": 2 * L, "eps0": first},
                accuracy=accuracy)
    sim = run.session.sim
    if from_eps0 > 0:
        x0 = sim.x_tip
        run.run_until(lambda: sim.x_tip > x0 + 2 * L)
        run.control(type="set_eps0", eps0=eps0)
    t0, w0 = sim.t, time.perf_counter()
    run.run_until(lambda: sim.t > t0 + limit * sim.p.relaxation_time)
    stops = run.session.run.tip_stops
    return run.session, sim.t - t0, time.perf_counter() - w0, stops


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--L", type=float, default=200)
    ap.add_argument("--eps0", default="0.03,0.04")
    ap.add_argument("--from-eps0", type=float, default=0.1)
    ap.add_argument("--accuracy", default="preview")
    ap.add_argument("--max-relaxation-times", type=float, default=1.5)
    a = ap.parse_args()
    print(f"L/d = {a.L:g}, {a.accuracy}, "
          f"{'fresh start' if a.from_eps0 <= 0 else f'moved from eps0 = {a.from_eps0:g}'}, "
          f"load {os.getloadavg()[0]:.1f}")
    print("eps0    G/G_lb  state     rule           rule t/τ  ran t/τ      wall s")
    for eps0 in map(float, a.eps0.split(",")):
        session, t, wall, stops = time_to_arrest(a.L, eps0, a.from_eps0, a.accuracy,
                                                 a.max_relaxation_times)
        p = session.p
        tau = p.eta / p.E
        ratio = p.G_over_G0 / limits(p)["V_to_0"]["G_over_G0"]
        rule = getattr(stops, "arrest_rule", "relaxation")
        print(f"{eps0:<7g} {ratio:<7.3f} {session.state:<9} {rule:<14} "
              f"{stops.arrest_after / tau:<9.5g} {t / tau:<12.5g} {wall:.2f}")


if __name__ == "__main__":
    main()
