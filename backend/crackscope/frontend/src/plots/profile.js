// The crack-tip opening u(i,m+1) - u(i,m) near the tip, just before and after a
// break, in units of eps_c d, with the paper's two references: a parabola
// (slow cracks; opening^2 linear in the distance behind the tip) and two
// parallel faces eps_c d apart (fast cracks).
import { Plotly, baseLayout, CONFIG, fontScale, xTicksFor, compactLegend, showKey } from './common.js';

export class ProfilePlot {
  constructor(el) {
    this.el = el;
    this.profile = null;
    this.dirty = true;
    Plotly().newPlot(el, this.traces(), this.layout(), CONFIG);
  }

  set(p) { this.profile = p; this.dirty = true; this.explain(''); }
  // `running` false: no run will bring a break (a watched session ended), so no key waits for one
  clear(running = true) { this.profile = null; this.running = running; this.dirty = true; this.explain(''); }
  // why the plot is empty, in its caption (an arrest before any break has no opening to show)
  explain(why) { const note = document.getElementById('profile-note'); if (note) note.textContent = why; }

  parabola(x, y) {
    // least squares of opening^2 = a + b * s, s = -x >= 0 behind the tip
    let n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    x.forEach((xi, i) => {
      if (xi > 0) return;
      const s = -xi; const v = y[i] * y[i];
      n++; sx += s; sy += v; sxx += s * s; sxy += s * v;
    });
    if (n < 3) return null;
    const b = (n * sxy - sx * sy) / (n * sxx - sx * sx || 1);
    const a = (sy - b * sx) / n;
    return x.filter((xi) => xi <= 0).map((xi) => Math.sqrt(Math.max(0, a - b * xi)));
  }

  traces() {
    const p = this.profile;
    if (!p) return [{ x: [], y: [], mode: 'lines', name: 'waiting for a break', showlegend: this.running !== false }];
    const behind = p.x.filter((xi) => xi <= 0);
    const par = this.parabola(p.x, p.after);
    return [
      { x: p.x, y: p.before, mode: 'lines', name: 'just before a break', line: { color: '#e67700', width: 2, dash: 'dash' } },
      { x: p.x, y: p.after, mode: 'lines', name: 'just after', line: { color: '#0b63ce', width: 2.5 } },
      { x: behind, y: par || [], mode: 'lines', name: 'parabolic (slow)', line: { color: '#2da44e', dash: 'dot' } },
      { x: [Math.min(...p.x), 0], y: [1, 1], mode: 'lines', name: 'parallel faces εc·d (fast)', line: { color: '#8250df', dash: 'dot' } },
    ];
  }

  layout() {
    return baseLayout({
      title: { text: 'Crack-tip opening', font: { size: 15 * fontScale() } },
      showlegend: !compactLegend(this.el),
      xaxis: { title: { text: 'column − tip (d)' }, nticks: xTicksFor(this.el) },
      yaxis: { title: { text: 'opening / (εc d)' }, rangemode: 'tozero' },
      legend: { x: 0.99, xanchor: 'right', y: 0.99, yanchor: 'top', bgcolor: 'rgba(255,255,255,0.8)',
        font: { size: 12 * fontScale() } },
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
}
