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
import os
from dataclasses import asdict, dataclass

from . import jsonsafe
from .accuracy import PRESETS, Accuracy
from .params import RunParams
from .run import run_point
from .steady import steady_for_G


@dataclass(frozen=True)
class Ladder:
    L: float
    ratios: tuple[float, ...]     # eps0 / eps_c
    fixed: tuple[float, ...]      # dt_frac of the fixed-step rows
    expected_s: float             # measured wall time of the whole ladder, two cores


#: Measured with ``crackscope accuracy`` (docs/accuracy.md).
LADDERS = {
    "quick": Ladder(L=20, ratios=(0.6, 0.857, 0.97, 0.99, 0.998), fixed=(0.5,),
                    expected_s=30),
    "long": Ladder(L=200, ratios=(0.571, 0.857, 0.97, 0.99, 0.998), fixed=(0.5, 0.125),
                   expected_s=300),
}


@dataclass
class Row:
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


def settings(ladder: Ladder) -> list[Accuracy]:
    fixed = PRESETS["standard"].with_(extrapolate=False, sites_per_step=None)
    return [*PRESETS.values(),
            *(fixed.with_(name=f"fixed dt_frac={f:g}", dt_frac=f) for f in ladder.fixed)]


def strip(ladder: Ladder, ratio: float) -> RunParams:
    L = ladder.L
    return RunParams(L=L, W=8 * L, a0=2 * L, eps0=0.35 * ratio)


def measure(ladder: Ladder, done=lambda row: None) -> list[Row]:
    rows = []
    for ratio in ladder.ratios:
        p = strip(ladder, ratio)
        V_ref = steady_for_G(p, p.G_over_G0).V
        for acc in settings(ladder):
            r = run_point(p, acc)
            row = Row(ratio, p.G_over_G0, acc.name, r.V, V_ref, r.V / V_ref - 1.0,
                      r.stop_reason, r.step_limited, r.sites_per_step, r.step_bound, r.wall_s)
            rows.append(row)
            done(row)
    return rows


def line(r: Row) -> str:
    flag = "  STEP-LIMITED" if r.step_limited else ""
    return (f"eps0/eps_c={r.eps0_over_epsc:<6g} {r.setting:<18} V={r.V:<10.6g} "
            f"error {100 * r.rel_error:+.3f} %  {r.stop_reason:<9} {r.wall_s:6.2f} s{flag}")


def table_markdown(rows: list[Row], ladder: Ladder) -> str:
    out = [f"L = {ladder.L:g}, W = 8 L, a0 = 2 L; reference: `crackscope steady` (no time step)", "",
           "| ε0/εc | G/G0 | setting | V | V steady | error | stop | V dt/d | step bound | wall s |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lim = " **step-limited**" if r.step_limited else ""
        out.append(f"| {r.eps0_over_epsc:g} | {r.G_over_G0:.4g} | {r.setting} | {r.V:.6g} | "
                   f"{r.V_ref:.6g} | {100 * r.rel_error:+.3f} % | {r.stop_reason}{lim} | "
                   f"{r.sites_per_step:.3g} | {100 * r.step_bound:.2g} % | {r.wall_s:.2f} |")
    return "\n".join(out)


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
