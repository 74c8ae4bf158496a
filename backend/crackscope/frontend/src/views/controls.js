// The control panel: reads and writes the form, exposes bindX(handler) hooks,
// and never touches the simulation or the socket itself.  `scenes` are the presets
// the page offers and `accuracies` the accuracy presets (from GET /api/scenes).

import { showEps0 } from './captions.js';

const $ = (id) => document.getElementById(id);
const PARAMS = ['E', 'eta', 'eps_c', 'd', 'L'];

export class Controls {
  constructor(scenes, accuracies) {
    this.scenes = scenes;
    this.el = {
      scene: $('scene'), eps0: $('eps0'), eps0Num: $('eps0-value'), gRead: $('g-readout'),
      acc: $('accuracy'), apply: $('apply'), play: $('play'), step: $('step'), reset: $('reset'),
      speed: $('speed'), speedOut: $('speed-value'), view: document.querySelectorAll('input[name=view]'),
      span: $('span'), x: $('exaggeration'), xOut: $('exaggeration-value'),
      zoom: $('zoom'), zoomOut: $('zoom-value'),
      png: $('export-png'), csv: $('export-csv'), link: $('copy-link'), note: $('scene-note'),
    };
    const option = (value, text) => Object.assign(document.createElement('option'), { value, textContent: text });
    for (const [name, sc] of Object.entries(scenes)) this.el.scene.appendChild(option(name, sc.label));
    for (const name of accuracies) this.el.acc.appendChild(option(name, name));
    // the exact eps0 (a preset's has more digits than the slider's steps): one value for
    // the box, the read-outs and the run
    this.eps0 = Number(this.el.eps0.value);
    this.el.eps0.addEventListener('input', () => {
      this.eps0 = Number(this.el.eps0.value);
      this.el.eps0Num.value = this.el.eps0.value;
      this.readout();
    });
    this.el.eps0Num.addEventListener('input', () => {
      const v = Number(this.el.eps0Num.value);
      if (!(v >= Number(this.el.eps0Num.min) && v <= Number(this.el.eps0Num.max))) return; // said on change
      this.eps0 = v;
      this.el.eps0.value = v;
      this.readout();
    });
    $('eps_c').addEventListener('input', () => this.syncEpsRange());
  }

  num(id) { return Number($(id).value); }

  get() {
    const s = {};
    for (const k of PARAMS) s[k] = this.num(k);
    s.eps0 = this.eps0;
    s.acc = this.el.acc.value;
    s.view = [...this.el.view].find((r) => r.checked).value;
    s.x = Number(this.el.x.value);
    s.speed = Number(this.el.speed.value);
    s.span = Number(this.el.span.value);
    s.zoom = Number(this.el.zoom.value);
    s.scene = this.el.scene.value;
    return s;
  }

  set(s) {
    $('controls').classList.remove('no-run');
    for (const k of PARAMS) $(k).value = s[k];
    this.syncEpsRange();
    this.eps0 = Number(s.eps0);
    this.el.eps0.value = s.eps0;
    this.el.eps0Num.value = showEps0(s.eps0);
    $('eps0-note').textContent = ''; // a clamp note belongs to the value it was about
    this.el.acc.value = s.acc;
    for (const r of this.el.view) r.checked = r.value === s.view;
    this.el.x.value = s.x; this.el.xOut.textContent = `×${Number(s.x).toFixed(1)}`;
    this.el.speed.value = s.speed; this.el.speedOut.textContent = `${Math.round(100 * s.speed)} %`;
    this.el.span.value = s.span;
    this.el.zoom.value = s.zoom; this.el.zoomOut.textContent = `×${s.zoom}`;
    this.showScene(s.scene);
    this.readout();
  }

  // the preset menu and its note name the run's preset, or custom ('')
  showScene(name) {
    this.el.scene.value = name in this.scenes ? name : '';
    this.el.note.textContent = this.scenes[name]?.note || '';
  }

  // no run on this page (a watched session ended): no value of an old run stays in a
  // control, and none that acts on a run (its picture's zoom and exaggeration, the link to
  // its setup) is offered
  showNoRun() {
    for (const e of [this.el.zoom, this.el.x, this.el.link]) e.disabled = true;
    this.el.scene.selectedIndex = -1;
    this.el.note.textContent = '';
    for (const k of PARAMS) $(k).value = '';
    this.el.eps0Num.value = '';
    this.el.acc.selectedIndex = -1;
    this.el.span.value = '';
    for (const r of this.el.view) r.checked = false;
    $('controls').classList.add('no-run');
    this.el.gRead.textContent = 'G/G0 = –';
  }

  showAccuracy(name) { this.el.acc.value = name; }

  // a viewer's view is the presenter's: shown, not chosen
  lockView() { for (const e of [...this.el.view, this.el.span]) e.disabled = true; }

  // exports only of what there is: a picture on the canvas, points on the plot
  setExportable(png, csv) {
    if (this.el.png.disabled === !png && this.el.csv.disabled === !csv) return;
    this.el.png.disabled = !png;
    this.el.csv.disabled = !csv;
  }

  syncEpsRange() {
    const ec = this.num('eps_c');
    // the largest step of the slider below 0.999 εc, so that box and slider end at one value
    const lo = Number(this.el.eps0.min);
    const step = Number(this.el.eps0.step);
    const max = (lo + Math.floor((0.999 * ec - lo) / step + 1e-9) * step).toFixed(4);
    this.el.eps0.max = max;
    this.el.eps0Num.max = max;
  }

  // every G/G0 on the page follows the slider at once (the server's stats confirm it)
  readout() {
    const g = (this.eps0 / this.num('eps_c')) ** 2;
    const lb = (2.4 * this.num('d')) / this.num('L');
    this.el.gRead.textContent = `G/G0 = ${g.toFixed(4)}` + (g < lb ? ' (below 2.4 d/L)' : '');
    $('stat-g').textContent = g.toFixed(4);
  }

  // the server's state; `pending` while a play/pause is on its way, `waiting` while the
  // server compiles its kernels (no frame yet): the button disabled and saying so
  setPlaying(playing, pending = null) {
    const b = this.el.play;
    b.textContent = this.waiting ? 'Waiting for kernels…' : pending === 'running' ? 'Starting…'
      : pending === 'paused' ? 'Pausing…' : playing ? 'Pause' : 'Play';
    b.setAttribute('aria-pressed', String(playing && !this.waiting));
    b.setAttribute('aria-busy', String(!!pending || !!this.waiting));
    b.classList.toggle('waiting', !!this.waiting);
    b.disabled = !!pending || !!this.waiting || !this.enabled;
  }

  // everything that drives the simulation: off until the page has one
  setEnabled(on) {
    this.enabled = on;
    const ids = ['play', 'step', 'reset', 'scene', 'eps0', 'eps0-value', 'apply', 'speed', 'E', 'eta',
      'eps_c', 'd', 'L', 'accuracy', 'share'];
    for (const id of ids) $(id).disabled = !on;
    $('controls').classList.toggle('inactive', !on);
  }

  // fn(eps0, note): a typed value outside the slider's range is set to its nearest end,
  // and `note` says so and why
  bindEps0(fn) {
    const eps0Note = $('eps0-note');
    this.el.eps0.addEventListener('input', () => { eps0Note.textContent = ''; fn(this.eps0, null); });
    this.el.eps0Num.addEventListener('change', () => {
      const typed = Number(this.el.eps0Num.value);
      const lo = Number(this.el.eps0Num.min);
      const hi = Number(this.el.eps0Num.max);
      const eps0 = Number.isFinite(typed) ? Math.min(hi, Math.max(lo, typed)) : this.eps0;
      const note = eps0 === typed ? null : typed > hi
        ? `ε0 = ${this.el.eps0Num.value} is not below εc = ${this.num('eps_c')} (the rule ε0 < εc, G/G0 < 1: at εc every crack-layer bond breaks at once); set to ${showEps0(eps0)}`
        : `ε0 = ${this.el.eps0Num.value} is not a strain from ${lo} to ${hi}; set to ${showEps0(eps0)}`;
      this.eps0 = eps0;
      this.el.eps0.value = eps0;
      this.el.eps0Num.value = showEps0(eps0);
      this.readout();
      eps0Note.textContent = note ? `${note}.` : '';
      fn(eps0, note);
    });
  }
  bindScene(fn) {
    this.el.scene.addEventListener('change', () => {
      this.el.note.textContent = this.scenes[this.el.scene.value]?.note || '';
      fn(this.el.scene.value);
    });
  }
  bindApply(fn) { this.el.apply.addEventListener('click', () => fn(this.get())); }
  bindPlay(fn) { this.el.play.addEventListener('click', fn); }
  bindStep(fn) { this.el.step.addEventListener('click', fn); }
  bindReset(fn) { this.el.reset.addEventListener('click', fn); }
  bindSpeed(fn) {
    this.el.speed.addEventListener('input', () => {
      const v = Number(this.el.speed.value);
      this.el.speedOut.textContent = `${Math.round(100 * v)} %`;
      fn(v);
    });
  }
  bindView(fn) {
    for (const r of this.el.view) r.addEventListener('change', () => fn(this.get()));
    this.el.span.addEventListener('change', () => fn(this.get()));
  }
  bindZoom(fn) {
    this.el.zoom.addEventListener('input', () => {
      this.el.zoomOut.textContent = `×${this.el.zoom.value}`;
      fn(Number(this.el.zoom.value));
    });
  }
  bindExaggeration(fn) {
    this.el.x.addEventListener('input', () => {
      const v = Number(this.el.x.value);
      this.el.xOut.textContent = `×${v.toFixed(1)}`;
      fn(v);
    });
  }
  bindExportPNG(fn) { this.el.png.addEventListener('click', fn); }
  bindExportCSV(fn) { this.el.csv.addEventListener('click', fn); }
  bindCopyLink(fn) { this.el.link.addEventListener('click', fn); }
}

// the read-out strip under the canvas
// `g`: the G/G0 of the page's slider when it drives the run (a stats message sent before
// the slider moved must not put the old value back); null: the server's
export function showStats(s, started, g = null) {
  const fmt = (v, p = 4) => (v === null || v === undefined ? '–' : Number(v).toPrecision(p));
  $('stat-state').textContent = s.state;
  const p = started ? started.params : { d: 1, E: 1, eta: 1 };
  if (!started) $('stat-t').textContent = fmt(s.t / (p.eta / p.E), 5); // else from the drawn frame
  const arrested = s.state === 'arrested';
  $('stat-v').textContent = arrested ? '0' : s.V_over_V0 === null ? '–' : fmt(s.V_over_V0, 3);
  $('stat-v-note').textContent = arrested ? '· arrested' : s.V_over_V0 === null ? '' : s.steady ? '· steady' : '· not yet steady';
  $('stat-g').textContent = Number(g ?? s.G_over_G0).toFixed(4);
  $('stat-breaks').textContent = `${s.breaks_stretch + s.breaks_shear}`;
  $('stat-fps').textContent = fmt(s.fps, 3);
}

// the time, the tip and the columns of the frame on the canvas, so that they agree with its
// lettering; beside them the window's columns (the window moves with the tip)
export function showFrameStats(f, started, cols) {
  $('stat-t').textContent = Number(f.t / (started.params.eta / started.params.E)).toPrecision(5);
  $('stat-x').textContent = String(f.tip);
  const drawn = Math.round(cols); // the frame's whole cells may reach sx - 1 past what is shown
  const wc = started.derived.window_columns; // the lab view's stretch may be wider than the window
  const beyond = drawn < wc + f.sx ? 0 : drawn - wc;
  $('stat-window').textContent = beyond ? `${wc} + ${beyond}` : `${Math.min(drawn, wc)} of ${wc}`;
  $('stat-window').title = beyond ? `${drawn} columns drawn: the simulated window's ${wc} and ${beyond} beyond it` : '';
}

export function clearStats() {
  for (const id of ['stat-state', 'stat-t', 'stat-x', 'stat-v', 'stat-g', 'stat-breaks', 'stat-fps', 'stat-window']) {
    $(id).textContent = '–';
  }
  $('stat-v-note').textContent = '';
}

export function showMessage(text, kind = 'info') {
  const el = $('message');
  el.textContent = text;
  el.title = text; // whole, where presenter mode cuts it to one line
  el.dataset.kind = kind;
}
