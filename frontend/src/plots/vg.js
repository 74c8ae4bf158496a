// log-log V/V0 against G/G0: this session's steady points, slope 1, the bounds.
import { Plotly, baseLayout, CONFIG } from './common.js';

const K1 = 2.4;
const FLOOR = 1e-4; // where arrested (V = 0) points sit on the log axis

export class VGPlot {
  constructor(el) {
    this.el = el;
    this.points = new Map(); // segment -> point
    this.live = null;
    this.dOverL = 1 / 200;
    this.dirty = true;
    Plotly().newPlot(el, this.traces(), this.layout(), CONFIG);
  }

  setLattice({ d, L }) { this.dOverL = d / L; this.dirty = true; }
  upsert(p) { this.points.set(p.segment, p); this.dirty = true; }
  setLive(g, v) { this.live = v > 0 ? { g, v } : null; this.dirty = true; }
  list() { return [...this.points.values()].sort((a, b) => a.G_over_G0 - b.G_over_G0); }

  traces() {
    const pts = this.list();
    const run = pts.filter((p) => !p.arrested);
    const stop = pts.filter((p) => p.arrested);
    const lb = K1 * this.dOverL;
    return [
      { x: run.map((p) => p.G_over_G0), y: run.map((p) => p.V_over_V0), mode: 'markers', name: 'steady points',
        marker: { size: 10, color: '#0b63ce' },
        error_y: { type: 'data', array: run.map((p) => p.V_err / (p.V / p.V_over_V0 || 1)), visible: true } },
      { x: stop.map((p) => p.G_over_G0), y: stop.map(() => FLOOR), mode: 'markers', name: 'arrested (V = 0)',
        marker: { size: 11, symbol: 'x', color: '#b3261e' } },
      { x: this.live ? [this.live.g] : [], y: this.live ? [this.live.v] : [], mode: 'markers', name: 'now',
        marker: { size: 12, symbol: 'circle-open', color: '#e67700', line: { width: 2 } } },
      { x: [1e-3, 1], y: [1e-3, 1], mode: 'lines', name: 'slope 1', line: { color: '#6e7781', dash: 'dash' } },
      { x: [lb, lb], y: [FLOOR / 2, 1e3], mode: 'lines', name: `lower bound 2.4 d/L = ${lb.toPrecision(2)}`,
        line: { color: '#b3261e', dash: 'dot' } },
      { x: [1, 1], y: [FLOOR / 2, 1e3], mode: 'lines', name: 'upper bound G/G0 = 1', line: { color: '#8250df', dash: 'dot' } },
    ];
  }

  layout() {
    return baseLayout({
      title: { text: 'V/V0 against G/G0', font: { size: 15 } },
      xaxis: { type: 'log', title: { text: 'G/G0' }, range: [-3, 0.15] },
      yaxis: { type: 'log', title: { text: 'V/V0' }, range: [-4.3, 2] },
    });
  }

  draw() {
    if (!this.dirty) return;
    this.dirty = false;
    Plotly().react(this.el, this.traces(), this.layout(), CONFIG);
  }

  csv() {
    const cols = ['segment', 'eps0', 'G_over_G0', 'V', 'V_err', 'V_over_V0', 'arrested', 'E', 'eta', 'eps_c', 'd', 'L'];
    const lines = [cols.join(',')];
    for (const p of this.list()) {
      const row = { ...p, ...p.params };
      lines.push(cols.map((c) => row[c]).join(','));
    }
    return lines.join('\n') + '\n';
  }
}
