// The whole setup in the URL query, so that a link reproduces it.
// `catalog` is the server's GET /api/scenes: the paper's RunParams (`defaults`), the
// presets (`scenes`) and the accuracy of a live run when the URL names none.

const NUM = ['E', 'eta', 'eps_c', 'd', 'L', 'eps0', 'x', 'speed', 'span', 'zoom'];
const FLAGS = ['paused', 'present'];
const VIEW_DEFAULTS = { view: 'lab', x: 1, speed: 1, span: 240, zoom: 1, scene: '', paused: false, present: false };

export function readSetup(catalog, search = location.search) {
  const q = new URLSearchParams(search);
  const sc = catalog.scenes[q.get('scene')];
  const defaults = { ...catalog.defaults, acc: catalog.live_accuracy, ...VIEW_DEFAULTS };
  const s = { ...defaults, ...(sc ? { ...sc.params, acc: sc.accuracy || defaults.acc } : {}) }; // a scene's values, then explicit ones
  for (const [k, v] of q) {
    if (!(k in defaults)) continue;
    if (FLAGS.includes(k)) s[k] = v === '1' || v === 'true';
    else if (NUM.includes(k)) {
      const x = Number(v);
      if (Number.isFinite(x) && x > 0) s[k] = x;
    } else s[k] = v;
  }
  return s;
}

export function setupQuery(s) {
  const q = new URLSearchParams();
  for (const k of ['scene', 'E', 'eta', 'eps_c', 'd', 'L', 'eps0', 'acc', 'view', 'x', 'speed', 'span', 'zoom']) {
    if (s[k] !== undefined && s[k] !== '') q.set(k, String(s[k]));
  }
  if (s.present) q.set('present', '1'); // 'paused' is read, never written: a link plays
  return q.toString();
}

// a viewer's page keeps its `watch` code: reloaded or its link copied, it watches again
export function writeSetup(s) {
  const watch = new URLSearchParams(location.search).get('watch');
  const url = `${location.pathname}?${watch ? `watch=${encodeURIComponent(watch)}&` : ''}${setupQuery(s)}`;
  history.replaceState(null, '', url);
  return location.href;
}

// RunParams of a setup: W and a0 follow L in the paper's ratios (8L and 2L);
// a live run is windowed, so W only bounds the initial crack.
export function runParams(s) {
  return { E: s.E, eta: s.eta, eps_c: s.eps_c, d: s.d, L: s.L, W: 8 * s.L, a0: 2 * s.L, eps0: s.eps0 };
}
