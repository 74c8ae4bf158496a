// Composition root: wires the socket, the views and the plots together.
import { LiveSocket } from './socket.js';
import { NetworkView } from './render/network.js';
import { gradientCss } from './render/colormap.js';
import { canvasRatio } from './render/viewframe.js';
import { TipPlot } from './plots/tip.js';
import { VGPlot } from './plots/vg.js';
import { ProfilePlot } from './plots/profile.js';
import { Controls, showStats, showFrameStats, clearStats, showMessage } from './views/controls.js';
import { readSetup, writeSetup, runParams } from './urlstate.js';
import { exportFigurePNG, exportCSV } from './export.js';
import { mountJobsPanel } from './views/jobs.js';
import { PlayState } from './views/playstate.js';
import { captionFor, headerLine, figureLines } from './views/captions.js';
import { presetStill } from './views/presetlabel.js';

// the presets and the paper's parameters, from the server (crackscope/scenes/*.json);
// the page offers the scenes it can run as plain parameters
const catalog = await fetch('/api/scenes').then((r) => r.json());
const SCENES = Object.fromEntries(Object.entries(catalog.scenes).filter(([, sc]) => !sc.effects));
catalog.scenes = SCENES;

let setup = readSetup(catalog);
const presenterBtn = document.getElementById('presenter');
applyPresenter(setup.present); // before the plots: they take their size and type from it

const canvas = document.getElementById('network');
const view = new NetworkView(canvas);
const tipPlot = new TipPlot(document.getElementById('tip-plot'));
const vgPlot = new VGPlot(document.getElementById('vg-plot'), catalog.accuracy);
const profilePlot = new ProfilePlot(document.getElementById('profile-plot'));
const controls = new Controls(SCENES, catalog.accuracy);
// ?watch=CODE: this page watches a presenter's shared session (it drives nothing)
const watchCode = new URLSearchParams(location.search).get('watch');
const socket = new LiveSocket(watchCode ? `${LiveSocket.defaultUrl()}?watch=${encodeURIComponent(watchCode)}` : undefined);
const cue = document.getElementById('cue');
document.getElementById('legend-bar').style.background = gradientCss();

let started = null;
let lastStats = null;
let everPlayed = false;
const play = new PlayState((state, pending) => {
  controls.setPlaying(state === 'running', pending);
  cue.hidden = !(state === 'paused' && !everPlayed && !pending);
});
const app = {
  frames: 0, unacked: 0, runs: 0, hello: null, drawn: 0, drawnFps: 0, setup: () => setup, started: () => started, lastStats: () => lastStats,
  points: () => vgPlot.list(), profile: () => profilePlot.profile, view, socket, vgPlot, tipPlot, profilePlot, play,
};
window.crackscope = app; // for the browser tests and the curious

controls.setEnabled(false);
controls.set(setup);
view.setExaggeration(setup.x);
syncView();

const sentence = (text) => text.charAt(0).toUpperCase() + text.slice(1);

function persist() { if (watchCode) return; setup = { ...controls.get(), present: setup.present, paused: setup.paused }; writeSetup(setup); }

function syncView() {
  view.setView({ mode: setup.view, span: setup.span, zoom: setup.zoom });
  showCaption();
}
function showCaption(text = captionFor(setup.view, setup.zoom)) { document.getElementById('caption').textContent = text; }

// presenter mode keeps the picture's aspect (a cell as wide as it is tall): the canvas has
// the height the layout gives it, and as many columns as fill its box at that aspect (at
// most the window's); a window narrower than that gets a narrower canvas, and columns the
// box cannot hold at that height (the whole window, a viewer's presenter's picture) a
// lower one.  A viewer draws the presenter's columns (`watchedCols`, from its frames).
// Returns the columns shown (at zoom 1; the strip's n rows are drawn in all but the
// renderer's 3 % margins above and below).
let watchedCols = null;
function fitPicture() {
  canvas.style.height = '';
  if (!setup.present) { canvas.style.width = ''; return setup.span; }
  const box = canvas.parentElement.clientWidth;
  const h = canvas.clientHeight;
  if (box < 8 || h < 8) { canvas.style.width = ''; return setup.span; } // not laid out
  const rows = (started ? started.derived.n : Math.round(setup.L / setup.d)) / 0.94;
  const windowCols = started ? started.derived.window_columns : Infinity;
  const cols = app.watching ? watchedCols || setup.span
    : setup.view === 'window' ? windowCols : Math.min(Math.round((box / h) * rows), windowCols);
  if (!Number.isFinite(cols)) { canvas.style.width = ''; return setup.span; }
  const w = (h * cols) / rows;
  canvas.style.width = `${Math.floor(Math.min(box, w))}px`;
  if (w > box) canvas.style.height = `${Math.floor((box * rows) / cols)}px`;
  return cols;
}

// what the server should send, in device pixels: the lab and tip views get the columns
// shown; zoom asks for more rows (the view then shows the middle of the strip)
function viewport() {
  const shown = fitPicture();
  const vp = view.resize();
  const dpr = canvasRatio(); // the canvas's own device pixels
  const z = setup.zoom || 1;
  const cap = (x) => Math.max(8, Math.min(8192, Math.round(x)));
  const whole = setup.view === 'window';
  return {
    width: cap(vp.width * dpr * (whole ? z : 1)), height: cap(vp.height * dpr * z),
    mode: whole ? 'window' : setup.view, span: Math.max(8, Math.round(shown / z)),
  };
}

function clearPanels() {
  for (const p of plots) p.last = -Infinity; // a cleared plot is redrawn at the next ticks, not on its clock
  document.getElementById('events').textContent = '';
  tipPlot.clear();
  profilePlot.clear();
  vgPlot.setLive(0, 0);
  view.clear();
  clearStats();
  lastStats = null;
}

function start() {
  clearPanels();
  const paused = !!setup.paused && !everPlayed;
  play.expect(paused ? 'paused' : 'running');
  const params = runParams(setup);
  const preset = presetStill(SCENES, setup.scene, params) || undefined; // named only while it is one
  socket.send({ type: 'start', params, preset, accuracy: setup.acc, paused, viewport: viewport() });
  socket.send({ type: 'speed', factor: setup.speed });
}

let jobsMounted = false;
socket.on('hello', (h) => {
  app.hello = h;
  if (!jobsMounted) mountJobs(h);
  jobsMounted = true;
  if (h.watching) {
    app.watching = h.watching;
    socket.send({ type: 'view', ...viewport() }); // frames of this canvas's size
    showMessage(`Watching shared session ${h.watching}: the presenter drives it.`);
    return;
  }
  showMessage(h.kernels_ready ? 'Connected; starting a simulation…'
    : 'The server is compiling its kernels (only on its first start after installing: up to a few minutes); the crack starts when they are ready.');
  start();
});
socket.on('shared', (m) => {
  const link = `${location.origin}/?watch=${m.code}`;
  showMessage(`Shared: code ${m.code}. Viewers open ${link}`);
  navigator.clipboard?.writeText(link).catch(() => {});
  app.shareCode = m.code;
});
socket.on('ended', (m) => { // the presenter left: nothing runs here any more
  socket.close();
  controls.setEnabled(false);
  play.reset('idle');
  started = null; // no frame's time or tip is shown again
  clearPanels();
  controls.showNoRun();
  showCaption('The shared session has ended: nothing runs on this page.');
  document.getElementById('stat-state').textContent = 'ended';
  showMessage(`${sentence(m.message)}.`, 'warn');
});
socket.on('busy', (m) => {
  controls.setEnabled(false);
  play.reset('idle');
  clearStats();
  view.clear();
  showCaption('Nothing runs on this page yet: it waits for a free simulation, and the canvas and read-outs stay empty until then.');
  const place = m.position
    ? `You are number ${m.position} of ${m.waiting} in line; this page joins by itself when a simulation frees.`
    : `This page joins by itself when one frees: asking again every ${Math.round(socket.retryMs / 1000)} s (try ${socket.attempts}).`;
  showMessage(`Every live simulation on this server is in use. ${place}`
    + (m.shared ? ` ${m.shared} shared session${m.shared === 1 ? ' is' : 's are'} running: ask the presenter for its code.` : ''), 'warn');
  document.getElementById('watch-form').hidden = false; // a class can watch meanwhile
});
socket.on('error', (m) => { play.settle(); showMessage(m.message, 'error'); });
socket.on('close', () => {
  if (socket.busy || socket.closedByUs) return; // busy: it asks again; closed by us: said why
  controls.setEnabled(false);
  play.reset('idle');
  showMessage('Disconnected; reconnecting…', 'error');
});
socket.on('started', (m) => {
  document.getElementById('watch-form').hidden = true;
  showCaption();
  started = m;
  app.runs++;
  clearPanels();
  view.setLattice(m.params);
  vgPlot.setLattice(m.params);
  tipPlot.setLattice(m.params);
  if (app.watching) { // show the presenter's parameters in the (disabled) controls
    setup = { ...setup, ...m.params, acc: m.accuracy, scene: presetStill(SCENES, m.scene, m.params) };
    controls.set(setup);
    showMessage(`Watching shared session ${app.watching}: ${headerLine(setup, SCENES[setup.scene])}`);
    play.finish('running');
    return;
  }
  if (setup.present) socket.send({ type: 'view', ...viewport() }); // its columns now that the window is known
  controls.setEnabled(true);
  play.confirm();
  const sc = SCENES[setup.scene];
  showMessage(headerLine(setup, sc));
});
socket.on('ack', (m) => play.ack(m.of, m.state));
// the tip passed intact crack-layer bonds: said under the read-outs (the run goes on, and
// the header keeps saying what runs)
socket.on('ligament', (m) => {
  const tau = started ? started.params.eta / started.params.E : 1;
  document.getElementById('events').textContent = `At t/τ = ${(m.t / tau).toPrecision(5)}: ${m.message}.`;
});
socket.on('stopped', (m) => { // arrested, shattered (bonds off the crack line broke), non-finite
  play.reset(m.reason === 'arrested' || m.reason === 'shattered' ? m.reason : 'stopped');
  showMessage(m.reason === 'shattered' ? `Shattered — no V–G point: ${m.message}` : sentence(m.message),
    m.reason === 'arrested' ? 'warn' : 'error');
});
socket.on('point', (p) => {
  if (!started) return;
  vgPlot.upsert({ ...p, source: 'live', accuracy: started.accuracy, dt: started.derived.dt, segment: `live:${p.segment}` });
});
socket.on('profile', (p) => profilePlot.set({ ...p, run: app.runs }));
socket.on('stats', (s) => {
  lastStats = s;
  tipPlot.add(s.t, s.x_tip);
  vgPlot.setLive(s.G_over_G0, s.V_over_V0 || 0);
  showStats(s, started, app.watching ? null : (setup.eps0 / setup.eps_c) ** 2);
  if (app.watching && Math.abs(setup.eps0 - s.eps0) > 1e-7) {
    setup = { ...setup, eps0: Number(s.eps0.toPrecision(6)) };
    setup.scene = presetStill(SCENES, started.scene, { ...started.params, eps0: s.eps0 });
    controls.set(setup);
    showMessage(`Watching shared session ${app.watching}: ${headerLine(setup, SCENES[setup.scene])}`);
  }
  document.getElementById('stat-fps').textContent = app.drawnFps ? app.drawnFps.toFixed(0) : '–';
  play.observe(s.state);
});
socket.on('frame', (f) => {
  app.frames++;
  app.unacked++;
  view.setFrame(f);
  const cover = f.gx * f.sx; // a viewer's canvas takes the presenter's columns at square cells
  if (app.watching && setup.present && !(Math.abs(cover - watchedCols) <= 0.02 * cover)) {
    watchedCols = cover;
    socket.send({ type: 'view', ...viewport() });
  }
});

// controls -> server
controls.bindEps0((eps0, note) => { // sent at once: the server keeps only the latest waiting
  if (!(eps0 > 0) || eps0 >= setup.eps_c) return;
  persist();
  if (started) { // a preset's ε0 moved is no longer that preset (and moved back, is again)
    setup.scene = presetStill(SCENES, started.scene, { ...started.params, eps0 });
    controls.showScene(setup.scene);
    writeSetup(setup);
  }
  showMessage(note ? `${note}. ${headerLine(setup, null)}` : headerLine(setup, null), note ? 'warn' : 'info');
  socket.send({ type: 'set_eps0', eps0 });
});
controls.bindScene((name) => {
  const sc = SCENES[name];
  if (!sc) return;
  setup = { ...setup, ...catalog.defaults, ...sc.params, scene: name };
  controls.set(setup);
  writeSetup(setup);
  start();
});
controls.bindApply((s) => { setup = { ...setup, ...s, scene: '' }; controls.set(setup); writeSetup(setup); start(); });
function togglePlay() {
  if (play.pending) return;
  everPlayed = true;
  const want = play.state === 'running' ? 'paused' : 'running';
  play.request(want);
  socket.send({ type: want === 'running' ? 'resume' : 'pause' });
}
controls.bindPlay(togglePlay);
cue.addEventListener('click', togglePlay);
controls.bindStep(() => { everPlayed = true; play.request('paused'); socket.send({ type: 'step', breaks: 1 }); });
controls.bindReset(() => { clearPanels(); socket.send({ type: 'reset' }); });
controls.bindSpeed((v) => { persist(); socket.send({ type: 'speed', factor: v }); });
controls.bindView(() => { persist(); syncView(); socket.send({ type: 'view', ...viewport() }); });
controls.bindZoom(() => { persist(); syncView(); socket.send({ type: 'view', ...viewport() }); });
controls.bindExaggeration((x) => { persist(); view.setExaggeration(x); });
controls.bindExportPNG(() => exportFigurePNG(canvas, figureLines(setup, started, lastStats),
  `crackscope-eps0-${setup.eps0}.png`));
controls.bindExportCSV(() => exportCSV(vgPlot.csv()));
document.getElementById('share').addEventListener('click', () => socket.send({ type: 'share' }));
controls.bindCopyLink(async () => {
  const href = writeSetup(setup);
  try { await navigator.clipboard.writeText(href); showMessage('Link copied.'); }
  catch { showMessage(href); }
});

// presenter mode: large type in page and plots, plots sized to the screen
function applyPresenter(on) {
  document.documentElement.classList.toggle('presenter', on);
  document.body.classList.toggle('presenter', on);
  presenterBtn.setAttribute('aria-pressed', String(on));
  presenterBtn.textContent = on ? 'Leave presenter mode' : 'Presenter mode';
  const span = document.getElementById('span'); // presenter mode draws the columns its aspect needs
  span.disabled = on;
  span.title = on ? 'presenter mode draws as many columns as keep the picture’s aspect' : '';
}
function togglePresenter() {
  setup = { ...setup, present: !setup.present };
  writeSetup(setup);
  applyPresenter(setup.present);
  relayoutPlots();
  socket.send({ type: 'view', ...viewport() });
}
presenterBtn.addEventListener('click', togglePresenter);

function relayoutPlots() {
  tipPlot.relayout = true; tipPlot.dirty = true; vgPlot.dirty = true; profilePlot.dirty = true;
  for (const id of ['tip-plot', 'vg-plot', 'profile-plot']) window.Plotly.Plots.resize(document.getElementById(id));
}

// keyboard: space plays/pauses, s steps, r resets, p presenter (not while typing in a field)
document.addEventListener('keydown', (e) => {
  const tag = (e.target.tagName || '').toLowerCase();
  if (['input', 'select', 'textarea', 'button'].includes(tag) || e.ctrlKey || e.metaKey || e.altKey) return;
  if (e.key === ' ') { e.preventDefault(); document.getElementById('play').click(); }
  else if (e.key === 's') document.getElementById('step').click();
  else if (e.key === 'r') document.getElementById('reset').click();
  else if (e.key === 'p') togglePresenter();
});

let resizeTimer = null;
window.addEventListener('resize', () => {
  clearTimeout(resizeTimer);
  resizeTimer = setTimeout(() => { relayoutPlots(); socket.send({ type: 'view', ...viewport() }); }, 150);
});

// a hidden tab pauses its run and picks it up again when shown
let resumeOnShow = false;
document.addEventListener('visibilitychange', () => {
  if (document.hidden && play.state === 'running') {
    resumeOnShow = true;
    socket.send({ type: 'pause' });
    play.request('paused');
  } else if (!document.hidden && resumeOnShow) {
    resumeOnShow = false;
    socket.send({ type: 'resume' });
    play.request('running');
  }
});

// drawing decoupled from the stream: one requestAnimationFrame loop
// a plotly redraw takes 10-150 ms of the main thread on a slow machine whatever the call
// (react, restyle and extendTraces all replot), and each one costs the canvas a frame or
// two: each plot at most this often (the x_tip history and the tip opening change slowly;
// the V-G plot's points are rare, its "now" mark moves with V), one per turn, in a task of
// its own just after a new frame was painted, none while hidden
const PLOT_EVERY_MS = { tip: 2500, vg: 1000, profile: 2000 };
const plots = [['tip', tipPlot], ['vg', vgPlot], ['profile', profilePlot]].map(([k, plot]) => ({ plot, every: PLOT_EVERY_MS[k], last: 0 }));
let plotTurn = 0;
let plotQueued = false;
let lastNewDraw = 0;
let fpsT = performance.now();
let fpsN = 0;
function drawOnePlot() {
  plotQueued = false;
  if (document.hidden) return;
  const now = performance.now();
  for (let i = 0; i < plots.length; i++) {
    const p = plots[(plotTurn + i) % plots.length];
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
    if (started) showFrameStats(view.drawnFrame, started, view.lastGeom.cols);
  }
  // frames drawn or replaced unseen: the server keeps at most two on their way
  for (; app.unacked > 0; app.unacked--) socket.send({ type: 'seen' });
  if (now - fpsT >= 1000) { app.drawnFps = ((app.drawn - fpsN) * 1000) / (now - fpsT); fpsT = now; fpsN = app.drawn; }
  const due = plots.some((p) => p.plot.dirty && now - p.last >= p.every);
  if (due && !plotQueued && (drewNew || now - lastNewDraw > 100)) { plotQueued = true; setTimeout(drawOnePlot, 0); }
  requestAnimationFrame(frameLoop);
}
requestAnimationFrame(frameLoop);

// the sweep form's choices (accuracy presets, sweepable parameters) come with `hello`
function mountJobs(hello) {
  fetch('/api/health').then((r) => r.json()).then((h) => {
    mountJobsPanel(document.getElementById('jobs-panel'), {
      base: '/api/jobs', available: !!h.jobs, vgPlot, accuracy: () => setup.acc,
      accuracies: hello.accuracy, sweepable: hello.sweepable,
    });
  }).catch(() => {});
}

if (!watchCode) writeSetup(setup);
socket.connect();
