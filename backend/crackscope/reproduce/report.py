"""The report: the comparison table, numbers.json, the HTML page (plotly, inlined) and PNGs."""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Callable

from .. import jsonsafe
from .common import rel
from .plots import figure_axes, to_plotly, to_png
from .runinfo import header_html

PAPER = {"k2": 0.64, "slope": 0.5, "k1": 2.4, "k1k2sq": 2.4 * 0.64 ** 2,
         "nu400": 1.13, "nu200": 1.23, "nu100": 1.25, "upper": 1.0}
#: the modules each row of PAPER comes from (``--only k2`` runs fig5)
ROW_MODULES = {"k2": ("fig5",), "slope": ("fig5",), "k1": ("k1",), "k1k2sq": ("k1", "fig5"),
               "nu400": ("beyond",), "nu200": ("beyond",), "nu100": ("beyond",),
               "upper": ("upper",)}
#: the quick report's tolerances (issue 7)
TOL = {"k2": (0.62, 0.67), "k1": (2.0, 2.9), "nu": 0.2}


def table(nums: dict) -> list[dict]:
    """The comparison rows of the modules that ran (a report of ``--only`` has fewer)."""
    f5, k1, bey, up = (nums.get(k) for k in ("fig5", "k1", "beyond", "upper"))
    ex = {r["L_over_d"]: r for r in bey["exponents"]} if bey else {}
    rows = []
    if f5:
        rows += [("k2 (sigma_M/sigma0 = k2 (L/d)^1/2)", f5["k2"], PAPER["k2"],
                  "fit with slope 1/2 over the sparse static solves, L/d >= 20"),
                 ("slope of log sigma_M vs log L/d", f5["slope"], PAPER["slope"],
                  "free fit, same points")]
    if k1:
        rows += [(f"k1 (time stepping, bisection at L/d = {k1['L_over_d']})", k1["k1"],
                  PAPER["k1"], f"bracket [{k1['k1_lo']:.4g}, {k1['k1_hi']:.4g}]"),
                 (f"k1 (static, same lattice, L/d = {k1['L_over_d']})",
                  k1["k1_static_same_lattice"], PAPER["k1"],
                  "(sigma0/sigma_M)^2 L/d, sparse solve")]
    if 200 in ex:
        rows.append(("k1 (exact V -> 0 limit, L/d = 200)", ex[200]["k1_exact"], PAPER["k1"],
                     "steady solver / semi-infinite Wiener-Hopf"))
    if k1 and f5:
        rows.append(("k1 k2^2", k1["k1"] * f5["k2"] ** 2, PAPER["k1k2sq"],
                     "paper: 2.4 x 0.64^2; the relation k1 = k2^-2 holds if 1"))
    if bey:
        rows += _beyond_rows(bey, ex)
    if up:
        rows += _upper_rows(up)
    out = []
    for q, ours, paper, note in rows:
        out.append({"quantity": q, "ours": ours, "paper": paper,
                    "difference": (ours - paper) if paper is not None else None, "note": note})
    return out


def _beyond_rows(bey: dict, ex: dict) -> list[tuple]:
    rows = []
    ts = bey.get("time_stepping", {})
    for n in (400, 200, 100):
        if n in ex:
            rows.append((f"nu at d/L = 1/{n} (exact steady solver)", ex[n]["nu"],
                         PAPER[f"nu{n}"], "three central of 7 log-spaced points, 3 G_lb..0.5"))
        if str(n) in ts:
            rows.append((f"nu at d/L = 1/{n} (time stepping)", ts[str(n)]["nu_time_stepping"],
                         PAPER[f"nu{n}"], "the same three points, time-stepped"))
    for n in sorted(ex):
        if n not in (100, 200, 400):
            rows.append((f"nu at d/L = 1/{n} (beyond the paper)", ex[n]["nu"], None,
                         f"exact steady solver; all seven points: {ex[n]['nu_all7']:.4f}"))
    lim = bey.get("limits")
    if lim:
        rows.append(("k1 as d/L -> 0 (beyond the paper)", lim["k1_limit"], PAPER["k1"],
                     "exact: 1 + sqrt 2, approached as exp(-pi d/(4L))"))
        rows.append(("k2 as d/L -> 0 (beyond the paper)", lim["k2_limit"], PAPER["k2"],
                     "exact: (1 + sqrt 2)^-1/2"))
    for n, v in ts.items():
        if int(n) not in (100, 200, 400):
            rows.append((f"nu at d/L = 1/{n} (time stepping)", v["nu_time_stepping"], None,
                         f"steady solver at the same points: {v['nu_steady']:.4f}"))
    for c in bey.get("check", []):
        ext = c.get("V_over_V0_dt_extrapolated")
        v = ext if ext is not None else c["V_over_V0_time_stepping"][0]
        how = "dt -> 0 extrapolated" if ext is not None else f"dt_frac {c['dt_frac'][0]:g}"
        rows.append((f"V/V0 at d/L = 1/{c['L_over_d']}, G/G0 = {c['G_over_G0']:.3g} "
                     f"(time stepping, {how})", v, None,
                     f"exact steady solver: {c['V_over_V0_steady']:.5g} "
                     f"(rel. diff {rel(v, c['V_over_V0_steady']):+.2%})" + _step_note(c, ext)))
    return rows


def _upper_rows(up: dict) -> list[tuple]:
    rows = [("upper bound (G/G0 where V diverges)", up["upper_bound_G_over_G0"],
             PAPER["upper"], f"V/V0 -> (A/(1 - G/G0))^1/2, A = {up['A']:.4f}; at eps0 = eps_c: "
                             f"{up['eps0_eq_eps_c']}")]
    for row in up.get("time_stepped", []):
        rows.append((f"V/V0 at G/G0 = {row['G_over_G0']:g} (time stepping, standard)",
                     row["V_over_V0"], None,
                     f"exact steady solver: {row['V_over_V0_exact']:.5g} (rel. diff "
                     f"{row['rel_diff']:+.2%}); (2/(1 - G/G0))^1/2 = {row['asymptote']:.4g}"
                     + ("; step-limited" if row["step_limited"] else "")))
    return rows


def checks(nums: dict) -> dict:
    f5, k1, bey = nums.get("fig5"), nums.get("k1"), nums.get("beyond") or {}
    ex = {r["L_over_d"]: r for r in bey.get("exponents", [])}
    out = {}
    if f5:
        out["k2"] = TOL["k2"][0] <= f5["k2"] <= TOL["k2"][1]
    if k1:
        out["k1"] = TOL["k1"][0] <= k1["k1"] <= TOL["k1"][1]
    for n in (400, 200, 100):
        if n in ex:
            out[f"nu{n}"] = abs(ex[n]["nu"] - PAPER[f"nu{n}"]) <= TOL["nu"]
    for n, v in bey.get("time_stepping", {}).items():
        if int(n) in (100, 200, 400):
            out[f"nu{n}_time_stepping"] = abs(v["nu_time_stepping"] - PAPER[f"nu{n}"]) <= TOL["nu"]
    out["all"] = all(out.values())
    return out


def _f(v, digits=4):
    if v is None:
        return "–"
    if isinstance(v, float):
        return f"{v:+.{digits}f}" if False else f"{v:.{digits}g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.3e}"
    return str(v)


def markdown_table(rows: list[dict]) -> str:
    lines = ["| quantity | ours | paper | ours − paper | how |", "|---|---|---|---|---|"]
    for r in rows:
        d = r["difference"]
        lines.append(f"| {r['quantity']} | {_f(r['ours'])} | {_f(r['paper'])} | "
                     f"{'–' if d is None else f'{d:+.3f}'} | {r['note']} |")
    return "\n".join(lines)


def write(out: Path, figs: list[dict], nums: dict, meta: dict,
          clock: Callable[[], float] | None = None) -> dict:
    """table.md, the PNGs (each with its drawn axes), index.html and numbers.json, in that
    order; ``meta["wall_s"]`` is ``clock()`` (the run's seconds so far) as the page is
    written, so the page and numbers.json state the time to the end of the run."""
    out.mkdir(parents=True, exist_ok=True)
    rows = table(nums)
    chk = checks(nums)
    (out / "table.md").write_text(markdown_table(rows) + "\n")
    for name, part in nums.items():  # a part's own table (thin_strip.md)
        if isinstance(part, dict) and isinstance(part.get("markdown"), str):
            (out / f"{name}.md").write_text(part["markdown"] + "\n")
    axes = {f["id"]: figure_axes(f) for f in figs}
    for f in figs:
        to_png(f, out / f"{f['id']}.png", axes[f["id"]])
    body = _body(figs, axes, rows, chk)
    meta["wall_s"] = clock() if clock else meta.get("wall_s", 0.0)
    (out / "index.html").write_text(_head(meta) + header_html(meta) + body)
    doc = {"meta": meta, "table": rows, "checks": chk, "tolerances": TOL, **nums}
    (out / "numbers.json").write_text(jsonsafe.dumps(doc, indent=1))
    return doc


def _head(meta: dict) -> str:
    from plotly.offline import get_plotlyjs

    what = html.escape(meta["plan"] + (f", only {', '.join(meta['only'])}" if meta.get("only")
                                       else ""))
    return "\n".join([
        f"<!doctype html><html><head><meta charset='utf-8'><title>crackscope: "
        f"reproduction ({what})</title>",
        f"<script type='text/javascript'>{get_plotlyjs()}</script>",
        "<style>body{font-family:sans-serif;max-width:1250px;margin:auto}"
        "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 6px;"
        "font-size:13px}#run th{text-align:left;white-space:nowrap}</style></head><body>",
        f"<h1>Aoyanagi &amp; Okumura, reproduced ({what})</h1>\n"])


def _body(figs: list[dict], axes: dict, rows: list[dict], chk: dict) -> str:
    if not rows:
        return "\n" + _figures_html(figs, axes)
    parts = ["<h2>The paper's numbers and ours</h2><table><tr><th>quantity</th><th>ours</th>"
             "<th>paper</th><th>ours − paper</th><th>how</th></tr>"]
    for r in rows:
        d = r["difference"]
        parts.append(f"<tr><td>{html.escape(r['quantity'])}</td><td>{_f(r['ours'])}</td>"
                     f"<td>{_f(r['paper'])}</td><td>{'–' if d is None else f'{d:+.3f}'}</td>"
                     f"<td>{html.escape(r['note'])}</td></tr>")
    parts.append("</table>")
    parts.append(f"<p>Checks against the stated tolerances {html.escape(json.dumps(TOL))}: "
                 f"<code>{html.escape(json.dumps(chk))}</code></p>")
    return "\n" + "\n".join(parts) + "\n" + _figures_html(figs, axes)


def _figures_html(figs: list[dict], axes: dict) -> str:
    import plotly.io as pio

    parts = []
    for f in figs:
        parts.append(f"<h2>{html.escape(f['title'])}</h2>")
        parts.append(pio.to_html(to_plotly(f, axes[f["id"]]), full_html=False,
                                 include_plotlyjs=False, div_id=f"fig-{f['id']}"))
        parts.append(f"<p>{html.escape(f.get('caption', ''))}</p>")
    parts.append("<h2>Numbers</h2><p>Every number is in <code>numbers.json</code>.</p>"
                 "</body></html>")
    return "\n".join(parts)


def _step_note(check: dict, extrapolated) -> str:
    """A single fixed-step run's V is off by forward Euler's step error: say how far."""
    bound = (check.get("step_bound") or [None])[0]
    if extrapolated is not None or bound is None:
        return ""
    flag = ", flagged step-limited" if (check.get("step_limited") or [False])[0] else ""
    return f"; one run at one step: step error up to {bound:.1%}{flag}"
