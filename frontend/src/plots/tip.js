// x_tip(t): the tip position of this run, appended from the stats messages.
import { Plotly, baseLayout, CONFIG } from './common.js';

const MAX_POINTS = 6000;

export class TipPlot {
  constructor(el) {
    this.el = el;
    this.t = [];
    this.x = [];
    this.dirty = false;
    Plotly().newPlot(el, [{ x: [], y: [], mode: 'lines', name: 'x_tip(t)', line: { color: '#0b63ce', width: 2 } }],
      baseLayout({ title: { text: 'Tip position x_tip(t)', font: { size: 15 } }, showlegend: false,
        xaxis: { title: { text: 't' } }, yaxis: { title: { text: 'x_tip' } } }), CONFIG);
  }

  clear() { this.t = []; this.x = []; this.dirty = true; }

  add(t, x) {
    const n = this.t.length;
    if (n && this.t[n - 1] === t) return;
    this.t.push(t); this.x.push(x);
    if (this.t.length > MAX_POINTS) { // keep every other old point: bounded, shape kept
      const keep = (a) => a.filter((_, i) => i % 2 === 0 || i > a.length - 500);
      this.t = keep(this.t); this.x = keep(this.x);
    }
    this.dirty = true;
  }

  draw() {
    if (!this.dirty) return;
    this.dirty = false;
    Plotly().restyle(this.el, { x: [this.t], y: [this.x] }, [0]);
  }
}
