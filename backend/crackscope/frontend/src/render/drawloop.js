// Drawing decoupled from the stream: one requestAnimationFrame loop.
// A plotly redraw takes 10-150 ms of the main thread on a slow machine whatever the call
// (react, restyle and extendTraces all replot), and each one costs the canvas a frame or
// two: each plot at most this often (the x_tip history and the tip opening change slowly;
// the V-G plot's points are rare, its "now" mark moves with V), one per turn, in a task of
// its own just after a new frame was painted, none while hidden.
const PLOT_EVERY_MS = { tip: 2500, vg: 1000, profile: 2000 };

// `plots`: { tip, vg, profile }; `app` counts frames (`unacked`, `drawn`, `drawnFps`,
// `lastSeq`); `onNewFrame()` after a frame not drawn before is on the canvas, `onTick()` every
// turn of the loop.  Returns
// `clearClocks()`: a cleared plot is redrawn at the next ticks, not on its clock.
export function startDrawLoop({ view, socket, app, plots, onNewFrame, onTick = () => {} }) {
  const clocks = Object.entries(plots).map(([k, plot]) => ({ plot, every: PLOT_EVERY_MS[k], last: 0 }));
  let plotTurn = 0;
  let plotQueued = false;
  let lastNewDraw = 0;
  let fpsT = performance.now();
  let fpsN = 0;
  function drawOnePlot() {
    plotQueued = false;
    if (document.hidden) return;
    const now = performance.now();
    for (let i = 0; i < clocks.length; i++) {
      const p = clocks[(plotTurn + i) % clocks.length];
      if (p.plot.dirty && now - p.last >= p.every) {
        p.last = now;
        p.plot.draw();
        plotTurn += i + 1;
        return;
      }
    }
  }
  function frameLoop(now) {
    let drewNew = false;
    if (view.draw() && view.lastDrawnSeq !== app.lastSeq) {
      app.lastSeq = view.lastDrawnSeq; app.drawn++; drewNew = true; lastNewDraw = now;
      onNewFrame();
    }
    // frames drawn or replaced unseen: the server keeps at most two on their way
    for (; app.unacked > 0; app.unacked--) socket.send({ type: 'seen' });
    if (now - fpsT >= 1000) { app.drawnFps = ((app.drawn - fpsN) * 1000) / (now - fpsT); fpsT = now; fpsN = app.drawn; }
    const due = clocks.some((p) => p.plot.dirty && now - p.last >= p.every);
    if (due && !plotQueued && (drewNew || now - lastNewDraw > 100)) { plotQueued = true; setTimeout(drawOnePlot, 0); }
    onTick();
    requestAnimationFrame(frameLoop);
  }
  requestAnimationFrame(frameLoop);
  return { clearClocks() { for (const p of clocks) p.last = -Infinity; } };
}
