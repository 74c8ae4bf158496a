// V–G points: identity (for merging repeats), grouping (one legend entry per source,
// L/d, accuracy and step flag) and colours.
export const LIVE_COLOUR = '#0b63ce';
export const SOURCE_COLOURS = ['#2da44e', '#bf8700', '#8250df', '#cf222e', '#1b7c83', '#953800', '#6e7781'];
const PARAMS = ['E', 'eta', 'eps_c', 'd', 'L', 'W', 'a0', 'eps0'];

// a point whose speed the time step limits (the engine flags it; see docs/accuracy.md)
export function isStepLimited(p) {
  return p.step_limited === true || p.limited_by === 'step' || /step/.test(p.stop_reason || '');
}

export function pointKey(p) {
  const params = PARAMS.map((k) => (p.params && p.params[k] !== undefined ? Number(p.params[k]).toPrecision(10) : ''));
  return [p.source === 'live' ? 'live' : `job ${p.job}`, p.accuracy || '', ...params].join('|'); // one job's point never hides another's
}

export function groupOf(p) {
  const ratio = p.params.L / p.params.d;
  const limited = isStepLimited(p);
  const src = p.source === 'live' ? 'this run' : (p.jobName || `job ${String(p.job).slice(0, 6)}`);
  const name = `${src} · L/d ${ratio} · ${p.accuracy || '?'}${limited ? ' · step-limited (hollow)' : ''}`;
  return { key: [p.source, p.job ?? '', ratio, p.accuracy, limited].join('|'), name, ratio, limited };
}
