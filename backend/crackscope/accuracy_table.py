"""The measurements of ``crackscope accuracy``: each preset's error in V against the exact steady
solver along the V–G curve, up to the upper end, and what it costs.

Every row is one run to its own stop rule, with its real stop reason; the
reference is ``steady_for_G`` (the Wiener–Hopf travelling wave: no time step at
all).  A fixed-step row shows what a step that does not follow the crack gives.
The default ladder is small enough to finish in a few minutes on two cores; the
``long`` ladder runs the paper's strip.
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import asdict, dataclass

from . import jsonsafe
from .accuracy import PRESETS, Accuracy
from .params import RunParams
from .run import run_point
from .steady import steady_for_G
from .wiener_hopf import static_tip_strain


@dataclass(frozen=True)
class Ladder:
    L: float
    ratios: tuple[float, ...]     # eps0 / eps_c
    fixed: tuple[float, ...]      # dt_frac of the fixed-step rows
    expected_s: float             # measured wall time of the whole ladder, two cores
    more_L: tuple[float, ...] = ()   # further strip heights, each with the same points
    #: points just above each strip's lower bound G_lb, as G/G_lb - 1 (before ``ratios``)
    above_lower_bound: tuple[float, ...] = ()

    def points(self) -> list[tuple[float, float]]:
        """(L, eps0/eps_c) of every point, strip by strip, slowest first."""
        out = []
        for L in (self.L, *self.more_L):
            g_lb = static_tip_strain(round(L)) ** -2
            near = [float(f"{(g_lb * (1 + x)) ** 0.5:.6g}") for x in self.above_lower_bound]
            out += [(L, r) for r in (*near, *self.ratios)]
        return out


#: Measured with ``crackscope accuracy`` (docs/accuracy.md).
LADDERS = {
    "quick": Ladder(L=20, ratios=(0.6, 0.857, 0.97, 0.99, 0.998), fixed=(0.5,),
                    expected_s=30),
    "long": Ladder(L=200, ratios=(0.571, 0.857, 0.97, 0.99, 0.998), fixed=(0.5, 0.125),
                   expected_s=300),
    # every preset's bound, from just above the lower bound (where the crack's speed is
    # most sensitive to its load) to 0.9999 eps_c, on a thin, a middle and the paper's strip
    "bounds": Ladder(L=11, more_L=(50, 200), above_lower_bound=(0.003, 0.03, 0.3),
                     ratios=(0.7, 0.9, 0.99, 0.9999), fixed=(), expected_s=7200),
}


@dataclass
class Row:
    L: float
    eps0_over_epsc: float
    G_over_G0: float
    setting: str
    V: float
    V_ref: float
    rel_error: float
    stop_reason: str
    step_limited: bool
    sites_per_step: float
    step_bound: float
    wall_s: float
    V_bound: float = math.inf     # the preset's stated bound (inf: a fixed-step row)
    rel_V_err: float = math.nan   # the run's own error bar V_err / V (step and statistics)

    @property
    def holds(self) -> bool:
        """Within the stated bound, or flagged."""
        return self.step_limited or abs(self.rel_error) <= self.V_bound


def settings(ladder: Ladder) -> list[Accuracy]:
    fixed = PRESETS["standard"].with_(extrapolate=False, sites_per_step=None)
    return [*PRESETS.values(),
            *(fixed.with_(name=f"fixed dt_frac={f:g}", dt_frac=f) for f in ladder.fixed)]


def strip(L: float, ratio: float) -> RunParams:
    return RunParams(L=L, W=8 * L, a0=2 * L, eps0=0.35 * ratio)


def measure_point(L: float, ratio: float, acc: Accuracy, V_ref: float | None = None) -> Row:
    """One preset (or fixed-step setting) at one point against the exact steady solver."""
    p = strip(L, ratio)
    V_ref = steady_for_G(p, p.G_over_G0).V if V_ref is None else V_ref
    r = run_point(p, acc)
    return Row(L, ratio, p.G_over_G0, acc.name, r.V, V_ref, r.V / V_ref - 1.0, r.stop_reason,
               r.step_limited, r.sites_per_step, r.step_bound, r.wall_s,
               acc.V_bound if acc.sites_per_step is not None else math.inf,
               r.V_err / r.V if r.V else math.nan)


def measure(ladder: Ladder, done=lambda row: None) -> list[Row]:
    rows = []
    for L, ratio in ladder.points():
        p = strip(L, ratio)
        V_ref = steady_for_G(p, p.G_over_G0).V
        for acc in settings(ladder):
            row = measure_point(L, ratio, acc, V_ref)
            rows.append(row)
            done(row)
    return rows


def line(r: Row) -> str:
    flag = "  STEP-LIMITED" if r.step_limited else ""
    return (f"L={r.L:<4g} eps0/eps_c={r.eps0_over_epsc:<7g} {r.setting:<18} V={r.V:<10.6g} "
            f"error {100 * r.rel_error:+.3f} %  {r.stop_reason:<9} {r.wall_s:6.2f} s{flag}")


def table_markdown(rows: list[Row], ladder: Ladder) -> str:
    Ls = ", ".join(f"{L:g}" for L in (ladder.L, *ladder.more_L))
    out = [f"L = {Ls}, W = 8 L, a0 = 2 L; reference: `crackscope steady` (no time step)", "",
           "| L/d | ε0/εc | G/G0 | setting | V | V steady | error | stated bound | stop | "
           "V dt/d | step bound | wall s |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lim = " **step-limited**" if r.step_limited else ""
        bound = "–" if math.isinf(r.V_bound) else f"{100 * r.V_bound:g} %"
        out.append(f"| {r.L:g} | {r.eps0_over_epsc:g} | {r.G_over_G0:.4g} | {r.setting} | "
                   f"{r.V:.6g} | {r.V_ref:.6g} | {100 * r.rel_error:+.3f} % | {bound} | "
                   f"{r.stop_reason}{lim} | {r.sites_per_step:.3g} | "
                   f"{_percent(r.step_bound)} | {r.wall_s:.2f} |")
    return "\n".join(out)


def _percent(v: float) -> str:
    return "none (the step sets V)" if math.isinf(v) else f"{100 * v:.2g} %"


def write_outputs(rows: list[Row], ladder: Ladder, out: str, complete: bool) -> None:
    """Every file is replaced whole, so an interrupted ladder leaves its finished rows."""
    md = table_markdown(rows, ladder) + ("" if complete else "\n\n(interrupted: partial)")
    _replace(os.path.join(out, "accuracy.md"), lambda fh: fh.write(md + "\n"))

    def write_csv(fh):
        w = csv.writer(fh)
        w.writerow(list(Row.__dataclass_fields__))
        w.writerows([list(asdict(r).values()) for r in rows])
    _replace(os.path.join(out, "accuracy.csv"), write_csv)
    doc = {"ladder": asdict(ladder), "complete": complete, "rows": [asdict(r) for r in rows]}
    text = jsonsafe.dumps(doc, indent=1)
    _replace(os.path.join(out, "accuracy.json"), lambda fh: fh.write(text))


def _replace(path: str, write) -> None:
    tmp = f"{path}.tmp"
    with open(tmp, "w", newline="") as fh:
        write(fh)
    os.replace(tmp, path)
