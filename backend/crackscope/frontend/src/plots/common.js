// Shared plotly layout bits (plotly.min.js is loaded as a classic script: window.Plotly).
export const Plotly = () => window.Plotly;

// plot type follows the page: larger in presenter mode and on wide screens
export function fontScale() {
  const root = parseFloat(getComputedStyle(document.documentElement).fontSize) || 16;
  return root / 16;
}

// x ticks that fit the plot area (the width less the side margins) with room between
// labels as wide as "10,000" at the plot's type
export function xTicksFor(el) {
  const s = fontScale();
  const area = (el.clientWidth || 400) - 68 * s;
  return Math.max(3, Math.min(6, Math.floor(area / (6 * 13 * s))));
}

// a projected or small plot (presenter mode, a phone) keeps its area for the data: its
// legend goes under it, into the figure's caption, as one compact line
export function compactLegend(el) {
  return document.body.classList.contains('presenter') || (el.clientWidth || 400) < 420 || (el.clientHeight || 300) < 300;
}

const GLYPHS = { circle: '●', square: '■', diamond: '◆', 'triangle-up': '▲', pentagon: '⬟', star: '★',
  hexagon: '⬢', cross: '✚', 'star-diamond': '✦', x: '✕' };

// the legend entries of `traces` as a line of the figure's caption (or none: `on` false)
export function showKey(el, traces, on) {
  const fig = el.closest('figure');
  if (!fig) return;
  let key = fig.querySelector('.plot-key');
  if (!on) { if (key) key.remove(); return; }
  if (!key) {
    key = document.createElement('span');
    key.className = 'plot-key';
    (fig.querySelector('figcaption') || fig).prepend(key);
  }
  key.replaceChildren(...traces.filter((t) => t.name && t.showlegend !== false).map((t) => {
    const item = document.createElement('span');
    const glyph = document.createElement('i');
    const sym = t.marker && [t.marker.symbol].flat()[0];
    glyph.textContent = t.mode === 'lines' ? (t.line && t.line.dash ? '┄' : '—')
      : GLYPHS[String(sym || 'circle').replace(/-open$/, '')] || '●';
    glyph.style.color = (t.marker && t.marker.color) || (t.line && t.line.color) || '#1b1f24';
    item.append(glyph, ` ${t.name}`);
    return item;
  }));
}

export function baseLayout(extra = {}) {
  const s = fontScale();
  return {
    margin: { l: Math.round(56 * s), r: Math.round(12 * s), t: Math.round(30 * s), b: Math.round(44 * s) },
    font: { family: 'system-ui, sans-serif', size: 13 * s, color: '#1b1f24' },
    paper_bgcolor: '#ffffff', plot_bgcolor: '#ffffff',
    showlegend: true,
    legend: { x: 0.01, y: 0.99, xanchor: 'left', yanchor: 'top', bgcolor: 'rgba(255,255,255,0.8)',
      borderwidth: 0, font: { size: 12 * s }, tracegroupgap: 0, itemsizing: 'constant' },
    ...extra,
    xaxis: { automargin: true, nticks: 6, ...(extra.xaxis || {}) },
    yaxis: { automargin: true, nticks: 8, ...(extra.yaxis || {}) },
  };
}

// on a phone the toolbar would sit over the plot's title: none there
export const CONFIG = { responsive: true, displaylogo: false, modeBarButtonsToRemove: ['lasso2d', 'select2d'],
  displayModeBar: window.matchMedia('(max-width: 800px)').matches ? false : 'hover' };
