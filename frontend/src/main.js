// Composition root: wires the socket, the views and the plots together.
import { LiveSocket } from './socket.js';
import { NetworkView } from './render/network.js';
import { gradientCss } from './render/colormap.js';
import { TipPlot } from './plots/tip.js';
import { VGPlot } from './plots/vg.js';
import { ProfilePlot } from './plots/profile.js';
import { Controls, showStats, showMessage } from './views/controls.js';
import { readSetup, writeSetup, runParams } from './urlstate.js';
import { exportCanvasPNG, exportCSV } from './export.js';
import { mountJobsPanel } from './views/jobs.js';

// the presets and the paper's parameters, from the server (crackscope/scenes/*.json);
// the page offers the scenes it can run as plain parameters
const catalog = await fetch('/api/scenes').then((r) => r.json());
const SCENES = Object.fromEntries(Object.entries(catalog.scenes).filter(([, sc]) => !sc.effects));
catalog.scenes = SCENES;

const canvas = document.getElementById('network');
const view = new NetworkView(canvas);
const tipPlot = new TipPlot(document.getElementById('tip-plot'));
const vgPlot = new VGPlot(document.getElementById('vg-plot'));
const profilePlot = new ProfilePlot(document.getElementById('profile-plot'));
const controls = new Controls(SCENES, catalog.accuracy);
const socket = new LiveSocket();
document.getElementById('legend-bar').style.background = gradientCss();

let setup = readSetup(catalog);
let started = null;
let playing = false;
let lastStats = null;
const app = { frames: 0, hello: null, setup: () => setup, started: () => started, points: () => vgPlot.list(), view, socket };
window.crackscope = app; // for the browser tests and the curious

controls.set(setup);
view.setExaggeration(setup.x);

function persist() { setup = controls.get(); writeSetup(setup); }

function viewport() {
  const vp = view.resize();
  return { width: vp.width, height: vp.height, mode: setup.view, span: setup.span };
}

function start() {
  playing = false;
  controls.setPlaying(false);
  socket.send({ type: 'start', params: runParams(setup), accuracy: setup.acc, paused: true, viewport: viewport() });
  socket.send({ type: 'speed', factor: setup.speed });
}

let jobsMounted = false;
socket.on('hello', (h) => {
  app.hello = h;
  if (!jobsMounted) mountJobs(h);
  jobsMounted = true;
  start();
});
socket.on('busy', (m) => showMessage(m.message, 'error'));
socket.on('error', (m) => showMessage(m.message, 'error'));
socket.on('close', () => showMessage(socket.busy ? 'Server busy.' : 'Disconnected; reconnecting…', 'error'));
socket.on('started', (m) => {
  started = m;
  view.setLattice(m.params);
  vgPlot.setLattice(m.params);
  tipPlot.clear();
  const sc = SCENES[setup.scene];
  showMessage(sc ? sc.note : `G/G0 = ${m.derived.G_over_G0.toFixed(4)}, lower bound 2.4 d/L = ${m.derived.lower_bound.toFixed(4)}`);
});
socket.on('stopped', (m) => showMessage(m.message, m.reason === 'arrested' ? 'warn' : 'error'));
socket.on('point', (p) => vgPlot.upsert(p));
socket.on('profile', (p) => profilePlot.set(p));
socket.on('stats', (s) => {
  lastStats = s;
  tipPlot.add(s.t, s.x_tip);
  vgPlot.setLive(s.G_over_G0, s.V_over_V0 || 0);
  showStats(s, started);
  playing = s.state === 'running';
  controls.setPlaying(playing);
});
socket.on('frame', (f) => { app.frames++; view.setFrame(f); });

// controls -> server
let eps0Timer = null;
controls.bindEps0((eps0) => {
  if (!(eps0 > 0) || eps0 >= setup.eps_c) return;
  persist();
  clearTimeout(eps0Timer);
  eps0Timer = setTimeout(() => socket.send({ type: 'set_eps0', eps0 }), 30);
});
controls.bindScene((name) => {
  const sc = SCENES[name];
  if (!sc) return;
  setup = { ...setup, ...catalog.defaults, ...sc.params, scene: name };
  controls.set(setup);
  writeSetup(setup);
  start();
});
controls.bindApply((s) => { setup = { ...s, scene: '' }; controls.set(setup); writeSetup(setup); start(); });
controls.bindPlay(() => {
  playing = !playing;
  controls.setPlaying(playing);
  socket.send({ type: playing ? 'resume' : 'pause' });
});
controls.bindStep(() => { playing = false; controls.setPlaying(false); socket.send({ type: 'step', breaks: 1 }); });
controls.bindReset(() => { tipPlot.clear(); socket.send({ type: 'reset' }); });
controls.bindSpeed((v) => { persist(); socket.send({ type: 'speed', factor: v }); });
controls.bindView(() => { persist(); socket.send({ type: 'view', ...viewport() }); });
controls.bindExaggeration((x) => { persist(); view.setExaggeration(x); });
controls.bindExportPNG(() => exportCanvasPNG(canvas, `crackscope-eps0-${setup.eps0}.png`));
controls.bindExportCSV(() => exportCSV(vgPlot.csv()));
controls.bindCopyLink(async () => {
  const href = writeSetup(setup);
  try { await navigator.clipboard.writeText(href); showMessage('Link copied.'); }
  catch { showMessage(href); }
});

// keyboard: space plays/pauses, s steps, r resets (not while typing in a field)
document.addEventListener('keydown', (e) => {
  const tag = (e.target.tagName || '').toLowerCase();
  if (['input', 'select', 'textarea', 'button'].includes(tag) || e.ctrlKey || e.metaKey || e.altKey) return;
  if (e.key === ' ') { e.preventDefault(); document.getElementById('play').click(); }
  else if (e.key === 's') document.getElementById('step').click();
  else if (e.key === 'r') document.getElementById('reset').click();
});

let resizeTimer = null;
window.addEventListener('resize', () => {
  clearTimeout(resizeTimer);
  resizeTimer = setTimeout(() => socket.send({ type: 'view', ...viewport() }), 150);
});

// drawing decoupled from the stream: one requestAnimationFrame loop
let lastPlots = 0;
function frameLoop(now) {
  view.draw();
  if (now - lastPlots > 250) {
    lastPlots = now;
    tipPlot.draw();
    vgPlot.draw();
    profilePlot.draw();
  }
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

writeSetup(setup);
socket.connect();
