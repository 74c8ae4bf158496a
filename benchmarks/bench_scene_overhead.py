"""Scene machinery overhead and the cost of each effect.

    python benchmarks/bench_scene_overhead.py [--L 40] [--W 400] [--steps 4000] [--repeat 3]

1. *Plain kernel*: ``kernels.advance`` called directly, once, on a state made
   by ``lattice.initial_state``, every optional effect off.
2. *Scene*: the same run through ``Scene -> scene_to_run -> Simulation`` and
   ``Simulation.advance`` in run_point-sized chunks (target: under 3 % more).
3. Each effect on by itself, through the scene machinery: its cost relative
   to (2).

Both (1) and (2) take the same steps on the same lattice (the crack runs, so
break events are included).  Best of ``--repeat``; the machine's other load
shows as noise of a few per cent.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from crackscope import kernels as K
from crackscope.lattice import initial_state
from crackscope.params import RunParams
from crackscope.scene import Scene, scene_to_run
from crackscope.stepper import Simulation
from crackscope.threads import running_on


def plain_kernel(p: RunParams, steps: int) -> float:
    s = initial_state(p)
    s.fst[K.HPREV] = 0.0
    ev = np.zeros((1 << 16, K.EVENT_FIELDS))
    est = np.zeros(K.ENERGY_FIELDS)
    hc = 0.5 * 0.25
    dt = hc * p.eta / p.k
    t0 = time.perf_counter()
    with running_on(K.threads_for_beads(s.buf[0].size)):
        K.advance(s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh, p.eps_c * p.d, hc, dt, 0.0,
                  p.crack_row, s.ist, s.fst, s.flags, ev, 0, steps, np.inf, 1 << 62, 1 << 62,
                  False, True, True, False, False, est, p.k, p.eta, False)
    return time.perf_counter() - t0


def through_scene(scene: Scene, steps: int, chunk: int) -> float:
    t0 = time.perf_counter()
    p, eff, acc = scene_to_run(scene)
    sim = Simulation(p, dt_frac=acc.dt_frac, dtype=acc.np_dtype, effects=eff, window=None)
    while sim.steps < steps and not sim.completed:
        sim.advance(max_steps=min(chunk, steps - sim.steps))
        sim.events()
    assert not sim.completed, "the crack reached the far edge: use a wider strip"
    return time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--L", type=float, default=40)
    ap.add_argument("--W", type=float, default=400)
    ap.add_argument("--eps0", type=float, default=0.15)
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--chunk", type=int, default=500)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    params = dict(L=a.L, W=a.W, a0=2 * a.L, eps0=a.eps0)
    p = RunParams(**params)
    base = dict(params=params, accuracy="standard")
    variants = {
        "all off (scene)": {},
        "inertia m=1": dict(effects=dict(inertia=dict(mass=1.0))),
        "disorder w=0.1": dict(effects=dict(disorder=dict(width=0.1, seed=1))),
        "energy budget": dict(outputs=dict(energy_budget=True)),
        "crack layer only": dict(effects=dict(shear_breaks=False)),
        "inertia+disorder+energy": dict(effects=dict(inertia=dict(mass=1.0),
                                                     disorder=dict(width=0.1, seed=1)),
                                        outputs=dict(energy_budget=True)),
    }
    # warm up (compile, caches)
    plain_kernel(p, 50)
    for v in variants.values():
        through_scene(Scene.model_validate(base | v), 50, 25)

    def best(fn):
        return min(fn() for _ in range(a.repeat))

    t_plain = best(lambda: plain_kernel(p, a.steps))
    rows = [("plain kernel (advance, effects off)", t_plain, None)]
    times = {}
    for name, v in variants.items():
        scene = Scene.model_validate(base | v)
        times[name] = best(lambda: through_scene(scene, a.steps, a.chunk))
    t_off = times["all off (scene)"]
    beads = p.beads
    print(f"lattice {p.columns} x {p.n + 1} = {beads} beads, {a.steps} steps, "
          f"chunks of {a.chunk}, best of {a.repeat}")
    print(f"{'variant':<38} {'wall s':>8} {'Mbead-steps/s':>14} {'vs plain':>9} {'vs off':>8}")
    for name, t, _ in rows:
        print(f"{name:<38} {t:8.3f} {beads * a.steps / t / 1e6:14.1f} {'':>9} {'':>8}")
    for name, t in times.items():
        print(f"{name:<38} {t:8.3f} {beads * a.steps / t / 1e6:14.1f} "
              f"{100 * (t / t_plain - 1):+8.1f}% {100 * (t / t_off - 1):+7.1f}%")
    print(f"\nscene machinery overhead (all off vs plain kernel): "
          f"{100 * (t_off / t_plain - 1):+.1f} % (target < 3 %)")


if __name__ == "__main__":
    main()
