// Composition root: wires the socket, the views and the plots together.
import { LiveSocket } from './socket.js';
import { NetworkView } from './render/network.js';
import { gradientCss } from './render/colormap.js';
import { startDrawLoop } from './render/drawloop.js';
import { viewOfFrames } from './render/viewframe.js';
import { TipPlot } from './plots/tip.js';
import { VGPlot } from './plots/vg.js';
import { ProfilePlot } from './plots/profile.js';
import { Controls, showStats, showFrameStats, clearStats, showMessage } from './views/controls.js';
import { readSetup, writeSetup, runParams } from './urlstate.js';
import { exportFigurePNG, exportCSV } from './export.js';
import { mountJobsPanel } from './views/jobs.js';
import { PlayState } from './views/playstate.js';
import { captionFor, headerLine as plainHeader, figureLines } from './views/captions.js';
import { presetStill } from './views/presetlabel.js';
import { viewport as viewportOf, applyPresenter, relayoutPlots } from './views/picture.js';
import { watchingLine, watchedSetup, followEps0, presenterColumns } from './views/viewer.js';
import { bindKeys, pauseWhileHidden, bindContrast } from './views/pageevents.js';
import { presenterToken, forgetToken, presenterUrl, mountSharePanel, mountViewerNotes } from './views/sharing.js';

// the presets and the paper's parameters, from the server (crackscope/scenes/*.json);
// the page offers the scenes it can run as plain parameters
const catalog = await fetch('/api/scenes').then((r) => r.json());
const SCENES = Object.fromEntries(Object.entries(catalog.scenes).filter(([, sc]) => !sc.effects));
catalog.scenes = SCENES;

let setup = readSetup(catalog);
applyPresenter(setup.present); // before the plots: they take their size and type from it

const canvas = document.getElementById('network');
const view = new NetworkView(canvas);
const tipPlot = new TipPlot(document.getElementById('tip-plot'));
const vgPlot = new VGPlot(document.getElementById('vg-plot'), catalog.accuracy);
const profilePlot = new ProfilePlot(document.getElementById('profile-plot'));
const controls = new Controls(SCENES, catalog.accuracy);
// ?watch=CODE: this page watches a presenter's shared session (it drives nothing)
const watchCode = new URLSearchParams(location.search).get('watch');
const socket = new LiveSocket(watchCode ? `${LiveSocket.defaultUrl()}?watch=${encodeURIComponent(watchCode)}`
  : presenterUrl(LiveSocket.defaultUrl(), () => setup.present)); // a presenter's token, once shared, takes its run back
const cue = document.getElementById('cue');
document.getElementById('legend-bar').style.background = gradientCss();

// the header's G/G0 line, with the steady solver's speed once its curve is here
const steadyV = (s) => vgPlot.predictV(Math.round(s.L / s.d), (s.eps0 / s.eps_c) ** 2);
const headerLine = (s, sc) => plainHeader(s, sc, steadyV(s));
let started = null;
let lastStats = null;
let resuming = false; // a presenter's page took its shared run back: its state comes with the stats
let everPlayed = false;
const play = new PlayState((state, pending) => {
  controls.setPlaying(state === 'running', pending);
  cue.hidden = !(state === 'paused' && !everPlayed && !pending && !app.watching); // a viewer starts nothing
});
const app = {
  frames: 0, unacked: 0, runs: 0, hello: null, drawn: 0, drawnFps: 0, setup: () => setup, started: () => started, lastStats: () => lastStats,
  points: () => vgPlot.list(), profile: () => profilePlot.profile, view, socket, vgPlot, tipPlot, profilePlot, play,
  figure: () => figureLines(setup, started, lastStats, view.drawnFrame), // the PNG's read-outs: its picture's instant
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

// the picture's setup (views/picture.js); a viewer draws the presenter's columns
// (`watchedCols`, from its frames)
let watchedCols = null;
const pictureSetup = () => ({
  present: setup.present, view: setup.view, span: setup.span, zoom: setup.zoom,
  rows: (started ? started.derived.n : Math.round(setup.L / setup.d)) / 0.94,
  windowCols: started ? started.derived.window_columns : Infinity,
  watchedCols: app.watching ? watchedCols || 0 : null,
});
const viewport = () => viewportOf(canvas, view, pictureSetup());

function clearPanels() {
  loop.clearClocks();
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
    controls.lockView();
    socket.send({ type: 'view', ...viewport() }); // frames of this canvas's size
    showMessage(`Watching shared session ${h.watching}: the presenter drives it.`);
    return;
  }
  if (h.resumed) { // the same run, code and points come back: nothing to start
    resuming = true; // the share panel says so
    return;
  }
  const lost = presenterToken();
  if (lost) { forgetToken(); showMessage(`Shared session ${lost.code} has ended meanwhile; this page starts a new run.`, 'warn'); }
  showMessage(h.kernels_ready ? 'Connected; starting a simulation…'
    : 'The server is compiling its kernels (only on its first start after installing: up to a few minutes); the crack starts when they are ready.');
  waitForKernels(!h.kernels_ready); // the note and a disabled Play/Pause stay until a first frame
  start();
});
mountSharePanel(socket, app, showMessage);
const watching = () => watchingLine(app.watching, setup, SCENES, steadyV(setup));
mountViewerNotes(socket, showMessage, watching);
socket.on('ended', (m) => { // the presenter left: nothing runs here any more
  socket.close();
  controls.setEnabled(false);
  play.reset('idle');
  started = null; // no frame's time or tip is shown again
  clearPanels();
  profilePlot.clear(false);
  vgPlot.clearLive(); // its points and lower bound went with it; job points stay
  controls.showNoRun();
  showCaption('Nothing runs on this page any more. To watch again, type the presenter’s new code in the box above.');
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
  vgPlot.loadCurve(Math.round(m.params.L / m.params.d)).then(() => { // the line the points will land on
    const sc = SCENES[setup.scene], said = document.getElementById('message').textContent; // no speed yet: now it can
    if (started !== m) return;
    if (app.watching && said === watchingLine(app.watching, setup, SCENES)) showMessage(watching());
    else if (!app.watching && said === plainHeader(setup, sc)) showMessage(headerLine(setup, sc));
  });
  tipPlot.setLattice(m.params);
  if (app.watching || resuming) { // show the presenter's parameters in the (disabled) controls
    setup = watchedSetup(setup, m, SCENES);
    controls.set(setup);
    if (resuming) { controls.setEnabled(true); controls.showAccuracy(m.accuracy); writeSetup(setup); socket.send({ type: 'view', ...viewport() }); return; }
    showMessage(watching());
    play.finish('running');
    return;
  }
  if (setup.present) socket.send({ type: 'view', ...viewport() }); // its columns now that the window is known
  controls.setEnabled(true);
  controls.showAccuracy(m.accuracy); // the run's, whatever the box said
  setup.acc = m.accuracy;
  play.confirm();
  const sc = SCENES[setup.scene];
  if (!controls.waiting) showMessage(headerLine(setup, sc));
});
function waitForKernels(on) { controls.waiting = on; play.emit(); }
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
  if (m.reason === 'arrested' && !profilePlot.profile) profilePlot.explain('No tip advance: nothing to show.');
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
  if (resuming) { resuming = false; everPlayed = true; play.finish(s.state); } // no start cue: it ran before
  const followed = app.watching && followEps0(setup, started, s, SCENES);
  if (followed) {
    setup = followed;
    controls.set(setup);
    showMessage(watching());
  }
  document.getElementById('stat-fps').textContent = app.drawnFps ? app.drawnFps.toFixed(0) : '–';
  play.observe(s.state);
});
socket.on('frame', (f) => {
  app.frames++;
  app.unacked++;
  if (controls.waiting) { waitForKernels(false); if (started && !app.watching) showMessage(headerLine(setup, SCENES[setup.scene])); }
  view.setFrame(f);
  if (app.watching) showWatchedView(f, f.gx * f.sx);
  const cols = app.watching && setup.present ? presenterColumns(f, watchedCols) : null;
  if (cols !== null) { watchedCols = cols; socket.send({ type: 'view', ...viewport() }); }
});

// a viewer's (disabled) view controls show the presenter's view, as its frames tell it
let watchedFrame = null;
function showWatchedView(f, cover) {
  const mode = viewOfFrames(f, watchedFrame) || setup.view;
  watchedFrame = f;
  const span = setup.present ? setup.span : Math.round(cover);
  if (mode === setup.view && span === setup.span) return;
  setup = { ...setup, view: mode, span };
  controls.set(setup);
  syncView();
}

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
  setup = { ...setup, ...catalog.defaults, ...sc.params, acc: sc.accuracy || setup.acc, scene: name };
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
controls.bindExportPNG(() => exportFigurePNG(canvas, app.figure(),
  `crackscope-eps0-${setup.eps0}.png`));
controls.bindExportCSV(() => exportCSV(vgPlot.csv()));
document.getElementById('share').addEventListener('click', () => socket.send({ type: 'share' }));
controls.bindCopyLink(async () => {
  const href = writeSetup(setup);
  try { await navigator.clipboard.writeText(href); showMessage('Link copied.'); }
  catch { showMessage(href); }
});

function togglePresenter() {
  setup = { ...setup, present: !setup.present };
  writeSetup(setup);
  applyPresenter(setup.present);
  relayoutPlots(tipPlot, vgPlot, profilePlot);
  socket.send({ type: 'view', ...viewport() });
}
document.getElementById('presenter').addEventListener('click', togglePresenter);

bindKeys(togglePresenter);
bindContrast();
pauseWhileHidden(socket, play, () => !!app.shareCode);

let resizeTimer = null;
window.addEventListener('resize', () => {
  clearTimeout(resizeTimer);
  resizeTimer = setTimeout(() => { relayoutPlots(tipPlot, vgPlot, profilePlot); socket.send({ type: 'view', ...viewport() }); }, 150);
});

const loop = startDrawLoop({
  view, socket, app, plots: { tip: tipPlot, vg: vgPlot, profile: profilePlot },
  onNewFrame: () => { if (started) showFrameStats(view.drawnFrame, started, view.lastGeom.cols); },
  onTick: () => controls.setExportable(!!view.frame, vgPlot.points.size > 0), // only what there is
});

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
