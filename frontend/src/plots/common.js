// Shared plotly layout bits (plotly.min.js is loaded as a classic script: window.Plotly).
export const Plotly = () => window.Plotly;

// plot type follows the page: larger in presenter mode and on wide screens
export function fontScale() {
  const root = parseFloat(getComputedStyle(document.documentElement).fontSize) || 16;
  return root / 16;
}

// x ticks that fit the plot's width with room between labels ("1,500" at the plot's type)
export function xTicksFor(el) {
  return Math.max(4, Math.min(6, Math.floor((el.clientWidth || 400) / (5 * 13 * fontScale()))));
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

export const CONFIG = { responsive: true, displaylogo: false, modeBarButtonsToRemove: ['lasso2d', 'select2d'] };
