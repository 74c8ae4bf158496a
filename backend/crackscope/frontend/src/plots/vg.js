// log-log V/V0 against G/G0: every point with its source (this run or a job), L/d,
// accuracy and step; one lower bound per L/d on the plot, slope 1, the upper bound.
import { Plotly, baseLayout, CONFIG, fontScale, compactLegend, showKey } from './common.js';
import { pointKey, isStepLimited, groupOf, SOURCE_COLOURS, LIVE_COLOUR } from './points.js';

const K1 = 2.4;
const FLOOR = 1e-4; // where arrested (V = 0) points sit on the log axis
const SYMBOLS = ['circle', 'square', 'diamond', 'triangle-up', 'pentagon', 'star', 'hexagon', 'cross'];

export class VGPlot {
  // `accuracies`: the server's accuracy presets, coarse to fine: a finer point is drawn larger
  constructor(el, accuracies = []) {
    this.el = el;
    this.accuracies = accuracies;
    this.points = new Map();   // merge key -> point (repeated points merged)
    this.segments = new Map(); // live segment -> merge key
    this.live = null;
    this.curves = new Map(); // L/d -> the steady solver's curve {G_over_G0, V_over_V0}
    this.dOverL = 1 / 200; // the run's d/L: the paper's before a run, null once it has gone
    this.dirty = true;
    Plotly().newPlot(el, this.traces(), this.layout(), CONFIG);
  }

  // the steady solver's V/V0 at G/G0 = g for L/d = ratio (log-log between its points): 0
  // below its lower bound, null where its curve is not known here
  predictV(ratio, g) {
    const c = this.curves.get(ratio);
    if (!c) return null;
    if (g <= c.lower_bound) return 0;
    const G = c.G_over_G0, V = c.V_over_V0;
    const i = G.findIndex((x) => x >= g);
    if (i <= 0) return null; // between the bound and the curve's first point, or beyond its last
    const f = Math.log(g / G[i - 1]) / Math.log(G[i] / G[i - 1]);
    return Math.exp(Math.log(V[i - 1]) + f * Math.log(V[i] / V[i - 1]));
  }

  setLattice({ d, L }) { this.dOverL = d / L; this.dirty = true; }

  // the steady solver's curve at the run's L/d, from the server (computed once per L/d there)
  loadCurve(ratio) {
    if (this.curves.has(ratio) || !Number.isInteger(ratio)) return Promise.resolve();
    this.curves.set(ratio, null);
    return fetch(`/api/steady/curve?L_over_d=${ratio}`).then((r) => (r.ok ? r.json() : null))
      .then((c) => { this.curves.set(ratio, c); this.dirty = true; })
      .catch(() => this.curves.delete(ratio));
  }

  // p: {segment, source: 'live'|'job', job?, G_over_G0, V, V_err, V_over_V0, arrested,
  //     params, accuracy, dt, step_limited?}
  upsert(p) {
    const key = pointKey(p);
    const old = this.segments.get(p.segment);
    if (old && old !== key) this.points.delete(old); // a live segment's eps0 cannot change, but be safe
    const prev = this.points.get(key);
    const merged = prev && prev.segment !== p.segment ? (prev.merged || 1) + 1 : (prev?.merged || 1);
    this.points.set(key, { ...p, merged });
    this.segments.set(p.segment, key);
    this.dirty = true;
  }

  // the run has gone: its points, its marker and its lower bound (a job's L/d keeps its own)
  clearLive() {
    for (const [k, p] of this.points) if (p.source === 'live') this.points.delete(k);
    for (const [s, k] of this.segments) if (!this.points.has(k)) this.segments.delete(s);
    this.live = null;
    this.dOverL = null;
    this.dirty = true;
  }

  // the marker moves when it would show: G changed, or V by more than 1 %
  setLive(g, v) {
    const next = v > 0 ? { g, v } : null;
    const same = next && this.live && next.g === this.live.g && Math.abs(Math.log(next.v / this.live.v)) < 0.01;
    if (same || (!next && !this.live)) return;
    this.live = next;
    this.dirty = true;
  }
  list() { return [...this.points.values()].sort((a, b) => a.G_over_G0 - b.G_over_G0); }

  traces() {
    const pts = this.list();
    const lattice = this.dOverL !== null ? [1 / this.dOverL] : [];
    const ratios = [...new Set([...pts.map((p) => p.params.L / p.params.d), ...lattice])].sort((a, b) => a - b);
    const symbol = (r) => SYMBOLS[ratios.indexOf(r) % SYMBOLS.length];
    const jobs = [...new Set(pts.filter((p) => p.source === 'job').map((p) => p.job))];
    const colour = (p) => (p.source === 'live' ? LIVE_COLOUR : SOURCE_COLOURS[jobs.indexOf(p.job) % SOURCE_COLOURS.length]);
    const groups = new Map();
    for (const p of pts) {
      const g = groupOf(p);
      if (!groups.has(g.key)) groups.set(g.key, { ...g, pts: [] });
      groups.get(g.key).pts.push(p);
    }
    const size = (acc) => (this.accuracies.includes(acc) ? 8 + 2 * this.accuracies.indexOf(acc) : 10);
    const out = [];
    for (const g of groups.values()) {
      const p0 = g.pts[0];
      const sym = symbol(g.ratio);
      const hollow = g.limited ? '-open' : '';
      const ys = g.pts.map((p) => (p.arrested ? FLOOR : p.V_over_V0));
      out.push({
        x: g.pts.map((p) => p.G_over_G0), y: ys, mode: 'markers', name: g.name,
        marker: {
          size: size(p0.accuracy) * fontScale(), color: colour(p0),
          symbol: g.pts.map((p) => (p.arrested ? 'x' : sym + hollow)),
          line: { width: g.limited ? 2 : 0.5, color: g.limited ? colour(p0) : '#1b1f24' },
        },
        error_y: { type: 'data', array: g.pts.map((p) => (p.arrested ? 0 : p.V_err / (p.V / p.V_over_V0 || 1))), visible: true },
        text: g.pts.map((p) => hover(p)), hoverinfo: 'text',
      });
    }
    for (const r of ratios) {
      const c = this.curves.get(r);
      if (c) out.push({ x: c.G_over_G0, y: c.V_over_V0, mode: 'lines', name: `steady solver, L/d = ${r}`, showlegend: false,
        hoverinfo: 'text', text: `steady solver (exact), L/d = ${r}`, line: { color: '#3d6ea5', width: 2.5 } });
    }
    out.push({ x: [1e-3, 1], y: [1e-3, 1], mode: 'lines', name: 'slope 1', showlegend: false, hoverinfo: 'skip',
      line: { color: '#6e7781', dash: 'dash', width: 1 } });
    for (const r of ratios) {
      const lb = K1 / r;
      out.push({ x: [lb, lb], y: [FLOOR / 2, 1e3], mode: 'lines', showlegend: false, hoverinfo: 'text',
        text: `lower bound 2.4 d/L = ${lb.toPrecision(2)} (L/d = ${r})`, line: { color: '#b3261e', dash: 'dot', width: 1.5 } });
    }
    out.push({ x: [1, 1], y: [FLOOR / 2, 1e3], mode: 'lines', showlegend: false, hoverinfo: 'text',
      text: 'upper bound G/G0 = 1', line: { color: '#8250df', dash: 'dot', width: 1.5 } });
    // the run now: a filled four-point star, a mark no point uses (hollow means step-limited);
    // the last trace and larger than any point, so that no point or line at its place hides it;
    // its fill lets the point it sits on show through (the run's own, once it is steady)
    const biggest = Math.max(0, ...out.map((t) => t.marker?.size || 0));
    out.push({ x: this.live ? [this.live.g] : [], y: this.live ? [this.live.v] : [], mode: 'markers', name: 'now (live, not yet a point)',
      showlegend: this.dOverL !== null, // not in a caption's key once the run has gone
      marker: { size: Math.max(15 * fontScale(), 1.4 * biggest), symbol: 'star-diamond', color: 'rgba(230, 119, 0, 0.5)', line: { width: 2, color: '#1b1f24' } },
      hoverinfo: 'x+y' });
    this.ratios = ratios;
    return out;
  }

  layout() {
    const s = fontScale();
    const notes = this.ratios.map((r, i) => ({ // one under the other
      x: Math.log10(K1 / r), y: 1, yshift: -i * 3.2 * 11.5 * s, yref: 'paper', yanchor: 'top', xanchor: 'left', showarrow: false,
      text: `2.4 d/L<br>(L/d ${r})`, font: { size: 11.5 * s, color: '#b3261e' }, align: 'left',
    }));
    notes.push({ x: 0, y: 0.5, yref: 'paper', xanchor: 'right', showarrow: false, textangle: -90, // along its line
      text: 'G = G0', font: { size: 11.5 * s, color: '#8250df' } });
    notes.push({ x: Math.log10(0.002), y: Math.log10(0.002), yanchor: 'bottom', showarrow: false, textangle: -28,
      text: 'slope 1', font: { size: 11.5 * s, color: '#6e7781' } });
    // a decade of V per label while labels have room, else every other one
    const area = (this.el.clientHeight || 350) - 80 * s;
    const dtickY = area / 6.3 < 2.4 * 13 * s ? 2 : 1;
    return baseLayout({
      title: { text: 'V/V0 against G/G0', font: { size: 15 * s } },
      showlegend: !compactLegend(this.el),
      xaxis: { type: 'log', title: { text: 'G/G0 = (ε0/εc)²' }, range: [-3, 0.15], exponentformat: 'power', dtick: 1 },
      yaxis: { type: 'log', title: { text: 'V/V0  (V0 = dE/η)' }, range: [-4.3, 2], exponentformat: 'power', dtick: dtickY },
      annotations: notes,
      legend: { x: 0.99, xanchor: 'right', y: 0.02, yanchor: 'bottom', bgcolor: 'rgba(255,255,255,0.85)',
        font: { size: 12 * s }, itemsizing: 'constant' },
    });
  }

  draw() {
    if (!this.dirty) return;
    this.dirty = false;
    const traces = this.traces();
    const layout = this.layout();
    Plotly().react(this.el, traces, layout, CONFIG);
    showKey(this.el, traces, !layout.showlegend);
  }

  csv() {
    const cols = ['source', 'job', 'segment', 'eps0', 'G_over_G0', 'V', 'V_err', 'V_over_V0', 'arrested',
      'step_limited', 'accuracy', 'dt', 'L_over_d', 'merged', 'E', 'eta', 'eps_c', 'd', 'L'];
    const lines = [cols.join(',')];
    for (const p of this.list()) {
      const row = { ...p, ...p.params, L_over_d: p.params.L / p.params.d, step_limited: isStepLimited(p), job: p.job ?? '' };
      lines.push(cols.map((c) => (row[c] === undefined || row[c] === null ? '' : row[c])).join(','));
    }
    return lines.join('\n') + '\n';
  }
}

function hover(p) {
  const src = p.source === 'live' ? 'this run' : p.jobName ? `${p.jobName} (job ${p.job})` : `job ${p.job}`;
  const v = p.arrested ? 'arrested (V = 0)' : `V/V0 = ${Number(p.V_over_V0).toPrecision(4)} ± ${(p.V_err / (p.V / p.V_over_V0 || 1)).toPrecision(2)}`;
  return `${src}<br>G/G0 = ${Number(p.G_over_G0).toPrecision(4)} (ε0 = ${p.eps0})<br>${v}` +
    `<br>L/d = ${p.params.L / p.params.d}, ${p.accuracy || '?'}${p.dt ? `, dt = ${Number(p.dt).toPrecision(3)}` : ''}` +
    (isStepLimited(p) ? '<br>speed limited by the time step' : '') + (p.merged > 1 ? `<br>seen ${p.merged}×` : '');
}
