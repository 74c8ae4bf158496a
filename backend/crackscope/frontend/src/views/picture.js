// Presenter mode's layout and what the page asks the server to draw.  `s`: the picture's
// setup ({ present, view, span, zoom }), the strip's `rows` as drawn (n / 0.94: the
// renderer keeps 3 % margins above and below), the simulated window's columns
// (`windowCols`, Infinity before a run) and, on a viewer's page, the presenter's columns
// (`watchedCols`; null on a presenter's).
import { canvasRatio } from '../render/viewframe.js';

// a viewer keeps square cells while they fill at least this share of its box
const SQUARE_FILL_MIN = 0.75;

// presenter mode keeps the picture's aspect (a cell as wide as it is tall): the canvas has
// the height the layout gives it, and as many columns as fill its box at that aspect (the
// lab view's stretch may reach past the window, the tip view at most the window's); a
// window narrower than that gets a narrower canvas, and columns the box cannot hold at
// that height (the whole window, a viewer's presenter's picture) a lower one; a viewer
// whose presenter shows far fewer columns than its box holds stretches them across it.
// Returns the columns shown (at zoom 1).
export function fitPicture(canvas, s) {
  canvas.style.height = '';
  if (!s.present) { canvas.style.width = ''; return s.span; }
  const box = canvas.parentElement.clientWidth;
  const h = canvas.clientHeight;
  if (box < 8 || h < 8) { canvas.style.width = ''; return s.span; } // not laid out
  const fill = Math.round((box / h) * s.rows);
  const cols = s.watchedCols !== null ? s.watchedCols || s.span
    : s.view === 'window' ? s.windowCols : s.view === 'lab' ? fill : Math.min(fill, s.windowCols);
  if (!Number.isFinite(cols)) { canvas.style.width = ''; return s.span; }
  const w = (h * cols) / s.rows;
  if (w > box) canvas.style.height = `${Math.floor((box * s.rows) / cols)}px`;
  // a presenter's columns that leave a wide blank at square cells (a plain page's 240):
  // drawn across the box, as a plain page does; a presenter-mode screen's keep their cells
  const across = s.watchedCols !== null && w < SQUARE_FILL_MIN * box;
  canvas.style.width = `${Math.floor(across ? box : Math.min(box, w))}px`;
  return cols;
}

// what the server should send, in device pixels: the lab and tip views get the columns
// shown; zoom asks for more rows (the view then shows the middle of the strip); presenter
// mode asks for a frame as fine as its canvas (one cell per device pixel at most)
export function viewport(canvas, view, s) {
  const shown = fitPicture(canvas, s);
  const vp = view.resize();
  const dpr = canvasRatio(); // the canvas's own device pixels
  const z = s.zoom || 1;
  const cap = (x) => Math.max(8, Math.min(8192, Math.round(x)));
  const whole = s.view === 'window';
  return {
    width: cap(vp.width * dpr * (whole ? z : 1)), height: cap(vp.height * dpr * z),
    mode: whole ? 'window' : s.view, span: Math.max(8, Math.round(shown / z)),
    ...(s.present ? { cell_px: 1 } : {}),
  };
}

// presenter mode: large type in page and plots, plots sized to the screen
export function applyPresenter(on) {
  const button = document.getElementById('presenter');
  document.documentElement.classList.toggle('presenter', on);
  document.body.classList.toggle('presenter', on);
  button.setAttribute('aria-pressed', String(on));
  button.textContent = on ? 'Leave presenter mode' : 'Presenter mode';
  const span = document.getElementById('span'); // presenter mode draws the columns its aspect needs
  span.disabled = on || new URLSearchParams(location.search).has('watch'); // a viewer's is the presenter's
  span.title = on ? 'presenter mode draws as many columns as keep the picture’s aspect' : '';
}

export function relayoutPlots(tipPlot, vgPlot, profilePlot) {
  tipPlot.relayout = true; tipPlot.dirty = true; vgPlot.dirty = true; profilePlot.dirty = true;
  for (const id of ['tip-plot', 'vg-plot', 'profile-plot']) window.Plotly.Plots.resize(document.getElementById(id));
}
