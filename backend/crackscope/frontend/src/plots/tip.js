// x_tip(t): the tip position of this run in x_tip/d against t/τ (slope = V/V0).
import { Plotly, baseLayout, CONFIG, fontScale, xTicksFor } from './common.js';

const MAX_POINTS = 6000;

export class TipPlot {
  constructor(el) {
    this.el = el;
    this.tau = 0.8;
    this.d = 1;
    this.clear();
    Plotly().newPlot(el, this.traces(), this.layout(), CONFIG);
  }

  setLattice({ E, eta, d }) { this.tau = eta / E; this.d = d; this.clear(); }
  clear() { this.t = []; this.x = []; this.dirty = true; this.relayout = true; }

  add(t, x) {
    const n = this.t.length;
    const tt = t / this.tau;
    if (n && this.t[n - 1] === tt) return;
    this.t.push(tt); this.x.push(x / this.d);
    if (this.t.length > MAX_POINTS) { // keep every other old point: bounded, shape kept
      const keep = (a) => a.filter((_, i) => i % 2 === 0 || i > a.length - 500);
      this.t = keep(this.t); this.x = keep(this.x);
    }
    this.dirty = true;
  }

  traces() {
    return [{ x: this.t, y: this.x, mode: 'lines', name: 'x_tip(t)', line: { color: '#0b63ce', width: 2 } }];
  }

  layout() {
    return baseLayout({ title: { text: 'Tip position x_tip(t)', font: { size: 15 * fontScale() } }, showlegend: false,
      xaxis: { title: { text: 't / τ   (τ = η/E)' }, exponentformat: 'none', separatethousands: true, nticks: xTicksFor(this.el) },
      yaxis: { title: { text: 'x_tip / d' }, exponentformat: 'none', separatethousands: true } });
  }

  draw() {
    if (!this.dirty) return;
    this.dirty = false;
    if (this.relayout) { this.relayout = false; Plotly().react(this.el, this.traces(), this.layout(), CONFIG); }
    else Plotly().restyle(this.el, { x: [this.t], y: [this.x] }, [0]);
  }
}
