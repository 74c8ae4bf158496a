"""Where the CPU goes while live pages run (used by bench_browser.py --cpu): seconds of CPU
per second of wall time (100 % = one core) of this process's threads, by role, and of
Chromium's processes, by type; and inside each page, what its main thread spent on the
canvas, on plotly and in long tasks (Performance API)."""

from __future__ import annotations

import threading

import psutil

#: installed in each page once: times each canvas draw, each plot redraw, each socket
#: message (decode included) and counts long tasks (> 50 ms on the main thread)
PAGE_TIMERS = """() => { const c = window.crackscope; if (c.timing) return;
  const T = c.timing = { draw: [0, 0], msg: [0, 0], long: [0, 0], plot: {} };
  const timed = (obj, name, slot) => { const f = obj[name].bind(obj);
    obj[name] = (...a) => { const t = performance.now(); const r = f(...a);
      if (r !== false) { slot[0] += performance.now() - t; slot[1]++; } return r; }; };
  timed(c.view, 'draw', T.draw);
  for (const [k, p] of [['x_tip', c.tipPlot], ['V-G', c.vgPlot], ['opening', c.profilePlot]]) {
    T.plot[k] = [0, 0]; timed(p, 'draw', T.plot[k]); }
  timed(c.socket.ws, 'onmessage', T.msg);
  new PerformanceObserver((l) => { for (const e of l.getEntries()) { T.long[0] += e.duration; T.long[1]++; } })
    .observe({ entryTypes: ['longtask'] });
}"""
PAGE_READ = "() => JSON.parse(JSON.stringify(window.crackscope.timing))"


def _threads() -> dict[int, tuple[str, float]]:
    names = {t.native_id: t.name for t in threading.enumerate()}
    role = {"crackscope-live": "simulation threads", "crackscope-test-server": "event loop",
            "MainThread": "benchmark driver"}
    return {t.id: (role.get(names.get(t.id, ""), "native (OpenMP workers)" if t.id not in names
                   else "other Python threads"), t.user_time + t.system_time)
            for t in psutil.Process().threads()}


def _chromium() -> dict[int, tuple[str, float]]:
    out = {}
    for p in psutil.Process().children(recursive=True):
        try:
            cmd, cpu = p.cmdline(), p.cpu_times()
        except psutil.Error:
            continue
        kind = next((a.split("=", 1)[1] for a in cmd if a.startswith("--type=")), None)
        name = (f"chromium {kind}" if kind else "chromium browser") if "chrom" in p.name() \
            else "playwright driver"
        out[p.pid] = (name, cpu.user + cpu.system)
    return out


def sample() -> dict[int, tuple[str, float]]:
    return {**_threads(), **{-pid: v for pid, v in _chromium().items()}}


def cpu_shares(a: dict, b: dict, seconds: float) -> dict[str, list[float]]:
    """Per role: the CPU % of each thread or process between samples ``a`` and ``b``."""
    out: dict[str, list[float]] = {}
    for key, (name, t1) in b.items():
        out.setdefault(name, []).append(100 * (t1 - a.get(key, (name, 0.0))[1]) / seconds)
    return out


def format_shares(shares: dict[str, list[float]]) -> str:
    parts = []
    for name, xs in sorted(shares.items(), key=lambda kv: -sum(kv[1])):
        xs = sorted((x for x in xs if x >= 0.5), reverse=True)
        if xs:
            each = f" ({' + '.join(f'{x:.0f}' for x in xs)})" if len(xs) > 1 else ""
            parts.append(f"{name} {sum(xs):.0f}{each}")
    return "; ".join(parts)


def format_page(a: dict, b: dict, seconds: float) -> str:
    def share(k0, k1):
        return 100 * (k1[0] - k0[0]) / 1000 / seconds, k1[1] - k0[1]
    draw, n = share(a["draw"], b["draw"])
    msg, m = share(a["msg"], b["msg"])
    longs, nl = share(a["long"], b["long"])
    plots = ", ".join(f"{k} {share(a['plot'][k], b['plot'][k])[0]:.0f} %" for k in b["plot"])
    return (f"canvas {draw:.0f} % ({1000 * draw / 100 * seconds / max(n, 1):.1f} ms x {n}), "
            f"messages {msg:.0f} % ({m}), plots: {plots}; long tasks {longs:.0f} % ({nl})")
