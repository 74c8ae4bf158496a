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
