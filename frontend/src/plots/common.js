// Shared plotly layout bits (plotly.min.js is loaded as a classic script: window.Plotly).
export const Plotly = () => window.Plotly;

export function baseLayout(extra = {}) {
  return {
    margin: { l: 58, r: 12, t: 30, b: 40 },
    font: { family: 'system-ui, sans-serif', size: 14, color: '#1b1f24' },
    paper_bgcolor: '#ffffff', plot_bgcolor: '#ffffff',
    showlegend: true,
    legend: { orientation: 'h', y: -0.34, x: 0, font: { size: 12 } },
    ...extra,
  };
}

export const CONFIG = { responsive: true, displaylogo: false, modeBarButtonsToRemove: ['lasso2d', 'select2d'] };
