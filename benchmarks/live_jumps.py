"""What a live session at the paper's size does when a slow crack (0.08) is moved
to 0.33, held, then to 0.345: one line per case (first move's time, hold), each a
scripted session (``live/scripted.py``) that repeats exactly.

    python benchmarks/live_jumps.py [--at 1490,1500,1510,1520] [--hold 10,30]
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "live"))
from test_shatter_after_jump import two_moves  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--at", default="1490,1500,1510,1520")
    ap.add_argument("--hold", default="10,30")
    a = ap.parse_args()
    for at, hold in itertools.product(*(map(float, x.split(",")) for x in (a.at, a.hold))):
        w = time.perf_counter()
        run = two_moves(at, hold)
        s, sim = run.session, run.session.sim
        stop = run.of_type("stopped")
        point = [m for m in run.of_type("point") if m["eps0"] == 0.345]
        what = (stop[-1]["reason"] + ": " + stop[-1]["message"] if stop else
                f"V/V0 = {point[-1]['V_over_V0']:.4g}" if point else s.state)
        print(f"first move at t = {at:g}, held {hold:g}: t = {sim.t:.5g}, x_tip = "
              f"{sim.x_tip:g}, tip idle {sim.t - s.segment.t_last_tip:.4g} -> {what} "
              f"({time.perf_counter() - w:.1f} s)", flush=True)


if __name__ == "__main__":
    main()
