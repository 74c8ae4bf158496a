"""Browser benchmark (not a test): frames drawn per second in real Chromium and the delay
from moving eps0 to the first drawn picture carrying it, with one or two live pages.

Counts requestAnimationFrame draws of new frames in the page (``crackscope.drawn``), not
messages received, and prints the frame each screen size gets (cells, bytes: frames are
sized to the canvas in device pixels).  Targets at 1920x1080: one page >= 30 drawn/s and
<= 150 ms; two pages >= 25 and <= 300 ms.

    .venv/bin/python benchmarks/bench_browser.py [--pages 1] [--seconds 6] [--trials 6]
        [--sizes 1920x1080,1280x800,390x844] [--scale 1] [--query "view=tip"]
        [--frame-rate 60] [--frontend DIR] [--watch] [--cpu] [--session-nice 10]

``--watch``: the first page shares its session and the others watch it (one simulation);
``--cpu``: after each row, where the CPU went (``browser_cpu``).  ``--session-nice``: the
server (in this process) leads a session of its own at that nice value, as under
``scripts/serve.sh`` (0: it shares the caller's session, as ``crackscope serve`` run from a
terminal does).  The last column is the
machine's 1-minute load average at the end of the row (the figures depend on what else
runs).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

from browser_cpu import PAGE_READ, PAGE_TIMERS, cpu_shares, format_page, format_shares, sample
from crackscope.api.priority import yield_to_browsers
from crackscope.api.testing import running_server
from crackscope.settings import Settings

CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]

#: in the page: set eps0 as the slider does, then time until a drawn frame carries it
EPS0_TO_PICTURE = """async (eps0) => {
    const el = document.getElementById('eps0');
    const t0 = performance.now();
    el.value = eps0; el.dispatchEvent(new Event('input'));
    const want = Math.fround(eps0);
    while (Math.fround(window.crackscope.view.drawnFrame.eps0) !== want) {
        await new Promise((r) => requestAnimationFrame(r));
        if (performance.now() - t0 > 5000) return null;
    }
    return performance.now() - t0;
}"""


FRAME = """() => { const c = window.crackscope, f = c.view.frame;
    return [f.gx, f.gy, f.bytes, c.view.canvas.width, c.view.canvas.height]; }"""


def open_pages(browser, url: str, args, width: int, height: int) -> list:
    pages = []
    for i in range(args.pages):
        page = browser.new_page(viewport={"width": width, "height": height},
                                device_scale_factor=args.scale)
        watch = f"watch={pages[0].evaluate('window.crackscope.shareCode')}&" if i and args.watch \
            else ""
        page.goto(f"{url}/?{watch}{args.query}")
        page.wait_for_function("window.crackscope && window.crackscope.frames > 10",
                               timeout=60_000)
        if args.watch and not i:
            page.click("#share")
            page.wait_for_function("window.crackscope.shareCode", timeout=10_000)
        pages.append(page)
    return pages


def measure(browser, url: str, args, width: int, height: int) -> str:
    pages = open_pages(browser, url, args, width, height)
    if args.cpu:
        for page in pages:
            page.evaluate(PAGE_TIMERS)
    pages[0].wait_for_timeout(1500)
    counts = "[window.crackscope.drawn, window.crackscope.frames, performance.now()]"
    n0 = [pg.evaluate(counts) for pg in pages]
    cpu0, page0, t0 = sample(), [pg.evaluate(PAGE_READ) for pg in pages if args.cpu], \
        time.monotonic()
    pages[0].wait_for_timeout(1000 * args.seconds)
    n1 = [pg.evaluate(counts) for pg in pages]
    cpu1, page1, t1 = sample(), [pg.evaluate(PAGE_READ) for pg in pages if args.cpu], \
        time.monotonic()
    drawn = [1000 * (b[0] - a[0]) / (b[2] - a[2]) for a, b in zip(n0, n1)]
    received = [1000 * (b[1] - a[1]) / (b[2] - a[2]) for a, b in zip(n0, n1)]
    gx, gy, nbytes, cw, ch = pages[0].evaluate(FRAME)
    delays = []
    for i in range(args.trials):
        eps0 = round(0.2 + 0.005 * ((i % 2) + 1), 4)
        d = pages[0].evaluate(EPS0_TO_PICTURE, eps0)
        delays.append(float("inf") if d is None else d)
        pages[0].wait_for_timeout(400)
    for page in pages:
        page.close()
    row = (f"| {width}x{height} (x{args.scale:g}) | {args.pages}{' (1 shared)' if args.watch else ''}"
           f" | {cw}x{ch} | {gx}x{gy} | "
           f"{nbytes / 1000:.0f} kB | {' / '.join(f'{x:.1f}' for x in drawn)} | "
           f"{' / '.join(f'{x:.1f}' for x in received)} | "
           f"{statistics.median(delays):.0f} ms / {max(delays):.0f} ms | {os.getloadavg()[0]:.1f} |")
    if args.cpu:
        print(f"{width}x{height}, {args.pages} page(s): CPU % (100 = one core) over "
              f"{t1 - t0:.1f} s: {format_shares(cpu_shares(cpu0, cpu1, t1 - t0))}")
        for k, (a, b) in enumerate(zip(page0, page1)):
            print(f"  page {k + 1} main thread: {format_page(a, b, t1 - t0)}")
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pages", type=int, default=1)
    ap.add_argument("--seconds", type=float, default=6.0)
    ap.add_argument("--trials", type=int, default=6)
    ap.add_argument("--sizes", default="1920x1080", help="screen sizes, e.g. 1920x1080,390x844")
    ap.add_argument("--scale", type=float, default=1.0, help="devicePixelRatio")
    ap.add_argument("--query", default="", help="extra URL setup, e.g. view=tip")
    ap.add_argument("--frame-rate", type=float, default=None,
                    help="the server's frame clock (CRACKSCOPE_FRAME_RATE; default: the setting's)")
    ap.add_argument("--frontend", type=Path, default=None, help="serve this frontend directory")
    ap.add_argument("--watch", action="store_true",
                    help="one shared session: the first page presents, the others watch")
    ap.add_argument("--cpu", action="store_true", help="print where the CPU went per row")
    ap.add_argument("--session-nice", type=int, default=10,
                    help="the server's session nice value, as scripts/serve.sh gives it (0: none)")
    args = ap.parse_args()
    if args.session_nice > 0 and os.getsid(0) != os.getpid():
        os.execvp("setsid", ["setsid", "-w", sys.executable, *sys.argv])
    sys.stdout.reconfigure(line_buffering=True)
    sizes = [tuple(int(x) for x in s.split("x")) for s in args.sizes.split(",")]
    from playwright.sync_api import sync_playwright

    extra = {k: v for k, v in (("frame_rate", args.frame_rate), ("frontend_dir", args.frontend))
             if v is not None}
    cpu_note = yield_to_browsers(args.session_nice) if args.session_nice > 0 else \
        "CPU: the server shares the caller's session"
    settings = Settings(max_live=max(2, args.pages), warmup=True,
                        db_path=".crackscope/bench-browser.db", **extra)
    with running_server(settings) as (url, _), \
            sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=CHROMIUM_ARGS)
        rows = [measure(browser, url, args, w, h) for w, h in sizes]
        browser.close()
    print(f"live pages in Chromium, {args.query or 'default view'}, frame clock "
          f"{settings.frame_rate:g}/s; {cpu_note}")
    print("| screen | pages | canvas (device px) | frame cells | frame bytes "
          "| drawn frames/s per page | received frames/s | eps0 -> picture: median / max | load |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
