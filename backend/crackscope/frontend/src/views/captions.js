// One-line texts: what the canvas shows, the header's G/G0 line, the PNG's read-outs.
const VIEWS = {
  lab: 'Lattice held still: the crack (black gap) runs through it; the view jumps ahead near the edge; grey: behind the simulated window.',
  tip: 'The view follows the tip: the numbered white material columns stream past as the crack runs.',
  window: 'The whole simulated window, which moves with the tip; the numbered white lines are material columns.',
};

export function captionFor(mode, zoom = 1) {
  return `${VIEWS[mode] || VIEWS.lab} Colour: bond strain / εc.`
    + (zoom > 1 ? ` Zoomed ×${zoom} on the tip.` : '');
}

// eps0 as the page shows it: four significant digits (a preset's may have many)
export const showEps0 = (e) => String(Number(Number(e).toPrecision(4)));

// `v`: the steady solver's V/V0 at this G (null while its curve is not known)
export function headerLine(s, scene, v = null) {
  const g = (s.eps0 / s.eps_c) ** 2;
  const lb = (2.4 * s.d) / s.L;
  const steady = v > 0 ? `a steady crack at V/V0 = ${v.toPrecision(2)} (one bond every ${(1 / v).toPrecision(2)} τ)` : 'a steady crack';
  const where = g < lb || v === 0 ? 'below the lower bound: no steady crack exists here, the tip stops'
    : g > 0.98 ? 'near the upper bound: V grows without bound' : `between the bounds: ${steady}`;
  return `${scene ? `${scene.label}: ` : ''}ε0 = ${showEps0(s.eps0)}, G/G0 = ${g.toFixed(4)} (lower bound 2.4 d/L = ${lb.toFixed(4)}; ${where})`;
}

// the read-outs of the picture: time, tip and ε0 of the drawn `frame` (the instant its
// lettering shows), V from the latest stats
export function figureLines(s, started, stats, frame = null) {
  const p = started ? started.params : s;
  const tau = p.eta / p.E;
  const v = stats && stats.V_over_V0 !== null && stats.V_over_V0 !== undefined
    ? `${Number(stats.V_over_V0).toPrecision(4)}${stats.steady ? ' (steady)' : ''}` : '–';
  const now = frame || (stats ? { t: stats.t, tip: (stats.x_tip / p.d).toPrecision(5), eps0: stats.eps0 } : null);
  const t = now ? (now.t / tau).toPrecision(5) : '–';
  const x = now ? String(now.tip) : '–';
  const e = now ? now.eps0 : s.eps0;
  const g = (e / p.eps_c) ** 2;
  return [
    `ε0 = ${Number(e).toPrecision(4)}   G/G0 = ${g.toPrecision(4)}   V/V0 = ${v}   t/τ = ${t}   x_tip/d = ${x}`,
    `E = ${p.E}, η = ${p.eta}, εc = ${p.eps_c}, d = ${p.d}, L = ${p.L} (L/d = ${p.L / p.d}), accuracy ${started ? started.accuracy : s.acc}; V0 = dE/η, τ = η/E — crackscope`,
  ];
}
