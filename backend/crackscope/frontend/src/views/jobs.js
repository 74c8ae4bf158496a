// Sweep-jobs panel: submit a sweep from the current parameters, watch progress bars,
// draw finished points on the V–G plot beside the live ones, download CSV, cancel.
// The server lists this browser's jobs only: they belong to its owner token, an HttpOnly
// cookie the page never reads (fetch sends it: same origin).
//
//   mountJobsPanel(container, api)
//     api.base       '/api/jobs'
//     api.available  false when the server has no jobs router
//     api.getParams  () => current run parameters {E, eta, eps_c, d, L, W, a0, eps0}
//                    (default: runParams(window.crackscope.setup()))
//     api.accuracy   () => current accuracy preset name (default: setup().acc or the first)
//     api.accuracies the accuracy presets, api.sweepable the sweepable parameters
//                    (default: those of the server's `hello`, window.crackscope.hello)
//     api.vgPlot     the VGPlot (default: window.crackscope.vgPlot); job points go in with
//                    upsert({segment: 'job:<id>:<i>', source: 'job', ...}); without a
//                    plot nothing is drawn
//     api.fetch      fetch implementation (tests)
// Returns { refresh(), stop() }.
import { runParams } from '../urlstate.js';

const ACTIVE = new Set(['queued', 'running']);

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null && v !== false) e.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children) if (c !== null && c !== undefined) e.append(c);
  return e;
}

// a sweepable parameter as the page writes it (its name stays the option's value)
const SYMBOL = { eps0: 'ε0', eps_c: 'εc', eta: 'η' };

function field(label, input) {
  return el('label', { class: 'jobs-field' }, label + ' ', input);
}

// the field names of this form (and of the explorer's lattice box) for a server 'loc'
const FIELD_NAMES = {
  'range.start': 'from', 'range.stop': 'to', 'range.num': 'points', range: 'from/to',
  values: 'values', accuracy: 'accuracy', name: 'label', param: 'sweep',
};
// the explorer sends W = 8L and a0 = 2L: their errors are the L the user typed
const FOLLOWS_L = { 'base.W': 'base.L', 'base.a0': 'base.L' };

export function fieldName(loc) {
  let key = (loc || []).filter((p) => p !== 'body').join('.');
  key = FOLLOWS_L[key] || key;
  if (FIELD_NAMES[key]) return FIELD_NAMES[key];
  if (key.startsWith('base.')) return `${key.slice(5)} (explorer's lattice)`;
  if (key.startsWith('values.')) return `value ${Number(key.slice(7)) + 1}`;
  return key || 'sweep';
}

export function describeError(status, body) {
  const d = body && body.detail;
  if (Array.isArray(d)) {
    const seen = new Set();
    const parts = [];
    for (const x of d) {
      const name = fieldName(x.loc);
      if (seen.has(name)) continue;
      seen.add(name);
      parts.push(`${name}: ${x.msg}`);
    }
    return parts.join('; ');
  }
  return typeof d === 'string' ? d : `HTTP ${status}`;
}

// a range that reaches eps_c has no steady crack: refused here (and by the server)
export function checkRange(spec) {
  if (!spec.range) return null;
  const { start, stop } = spec.range;
  const epsC = spec.param === 'eps_c' ? Math.min(start, stop) : Number(spec.base.eps_c ?? 0.35);
  const eps0 = spec.param === 'eps0' ? Math.max(start, stop) : Number(spec.base.eps0 ?? 0.2);
  if (!(eps0 >= epsC)) return null;
  const end = spec.param === 'eps0' ? (stop >= start ? 'to' : 'from') : (stop <= start ? 'to' : 'from');
  return `${end}: ε0 = ${eps0} is at or past εc = ${epsC} (G/G0 ≥ 1: every crack-layer bond `
    + 'breaks at once, there is no steady crack); end the range below εc.';
}

export function defaultParams() {
  const app = window.crackscope;
  return app && app.setup ? runParams(app.setup()) : {};
}

export function pointForPlot(job, p) {
  const r = p.result || {};
  const V = typeof r.V === 'number' ? r.V : NaN;
  return {
    segment: `job:${job.id}:${p.index}`, source: 'job', job: job.id, jobName: job.name || undefined,
    G_over_G0: r.G_over_G0, V_over_V0: r.V_over_V0, V, V_err: r.V_err ?? 0,
    arrested: r.stop_reason === 'arrested', stop_reason: r.stop_reason,
    step_limited: r.step_limited, limited_by: r.limited_by,
    accuracy: (job.spec || {}).accuracy, dt: r.dt,
    params: p.params, eps0: p.params ? p.params.eps0 : undefined,
  };
}

export async function mountJobsPanel(container, api = {}) {
  const base = api.base || '/api/jobs';
  const doFetch = api.fetch || ((...a) => fetch(...a));
  const getParams = api.getParams || defaultParams;
  const hello = (window.crackscope && window.crackscope.hello) || {};
  const ACCURACIES = api.accuracies || hello.accuracy || [];
  const SWEEPABLE = api.sweepable || hello.sweepable || [];
  const getAccuracy = api.accuracy || (() => {
    const app = window.crackscope;
    const acc = app && app.setup ? app.setup().acc : null;
    return ACCURACIES.includes(acc) ? acc : ACCURACIES[0];
  });
  const drawn = new Set(); // segments already on the plot
  const plot = () => api.vgPlot || (window.crackscope && window.crackscope.vgPlot) || null;

  const param = el('select', { name: 'param' }, ...SWEEPABLE.map((p) => el('option', { value: p }, SYMBOL[p] || p)));
  const start = el('input', { name: 'start', type: 'number', step: 'any', value: '0.05', size: 6 });
  const stop = el('input', { name: 'stop', type: 'number', step: 'any', value: '0.34', size: 6 });
  const num = el('input', { name: 'num', type: 'number', min: '1', step: '1', value: '12', size: 4 });
  const spacing = el('select', { name: 'spacing' }, el('option', { value: 'linear' }, 'linear'), el('option', { value: 'log' }, 'log'));
  const accuracy = el('select', { name: 'accuracy' }, ...ACCURACIES.map((a) => el('option', { value: a }, a)));
  const name = el('input', { name: 'name', type: 'text', placeholder: 'label (optional)', size: 14, maxlength: 200, 'aria-label': 'Sweep label (optional)' });
  const submit = el('button', { type: 'submit' }, 'Submit sweep');
  const message = el('p', { class: 'jobs-message', role: 'status', 'aria-live': 'polite' });
  const list = el('ul', { class: 'jobs-list' });
  const mineHead = el('h3', { class: 'jobs-group' }, 'Your jobs');
  const form = el('form', { class: 'jobs-form' },
    field('sweep', param), field('from', start), field('to', stop), field('points', num),
    field('spacing', spacing), field('accuracy', accuracy), field('label', name), submit);
  container.replaceChildren(el('h2', {}, 'Sweep jobs'), form, message, mineHead, list);
  if (SWEEPABLE.includes('eps0')) param.value = 'eps0'; // the load: the usual sweep
  accuracy.value = getAccuracy();

  if (api.available === false) {
    form.hidden = true;
    message.textContent = 'No sweep jobs on this server.';
    return { refresh: async () => {}, stop: () => {} };
  }

  let announced = null; // the job the message is about: it follows that job to its end
  function follow(jobs) {
    const job = jobs.find((j) => j.id === announced);
    if (!job || ACTIVE.has(job.status)) return;
    announced = null;
    const pr = job.progress;
    say(`Job ${job.name || job.id}: ${job.status}, ${pr.done} of ${pr.total} points`
      + `${pr.failed ? ` (${pr.failed} failed)` : ''}.`, job.status === 'done' ? 'ok' : 'error');
  }

  function say(text, kind = '') {
    message.textContent = text;
    message.dataset.kind = kind;
  }

  function spec() {
    const p = { ...getParams() };
    const swept = param.value;
    delete p[swept];
    return {
      base: p, param: swept, accuracy: accuracy.value, name: name.value.trim() || null,
      range: { start: Number(start.value), stop: Number(stop.value), num: Math.round(Number(num.value)), spacing: spacing.value },
    };
  }

  async function call(path, opts = {}) {
    const r = await doFetch(base + path, { credentials: 'same-origin', headers: { Accept: 'application/json', 'Content-Type': 'application/json' }, ...opts });
    let body = null;
    try { body = await r.json(); } catch { body = null; }
    return { status: r.status, ok: r.ok, body };
  }

  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    const sp = spec();
    const bad = checkRange(sp);
    if (bad) { say(`Not submitted: ${bad}`, 'error'); return; }
    submit.disabled = true;
    try {
      const r = await call('', { method: 'POST', body: JSON.stringify(sp) });
      if (r.status === 201 || r.status === 200) {
        announced = r.body.id;
        const job = r.body.name || r.body.id;
        say(r.status === 201 ? `Job ${job} queued (${r.body.progress.total} points).`
          : `Same sweep as job ${job}: showing it.`, 'ok');
        await refresh();
      } else if (r.status === 429) {
        say(`Queue full: ${describeError(r.status, r.body)}`, 'error');
      } else {
        say(`Not submitted: ${describeError(r.status, r.body)}`, 'error');
      }
    } catch (e) {
      say(`Not submitted (${e.message}).`, 'error');
    } finally {
      submit.disabled = false;
    }
  });

  function plotJob(job) {
    const vg = plot();
    if (!vg || !job.points) return;
    for (const p of job.points) {
      if (p.status !== 'done' || !p.result) continue;
      const seg = `job:${job.id}:${p.index}`;
      if (drawn.has(seg)) continue;
      const pt = pointForPlot(job, p);
      if (!(pt.V > 0) && !pt.arrested) continue; // instant or undefined: not on a log plot
      vg.upsert(pt);
      drawn.add(seg);
    }
    if (vg.draw) vg.draw();
  }

  function row(job) {
    const pr = job.progress;
    const bar = el('progress', { max: String(Math.max(1, pr.total)) });
    bar.value = pr.fraction * pr.total;
    const spec = job.spec || {};
    const r = spec.range;
    const what = r ? `${spec.param} ${r.start}…${r.stop} (${r.num}${r.spacing === 'log' ? ', log' : ''})`
      : `${spec.param} ∈ {${(spec.values || []).join(', ')}}`;
    const li = el('li', { class: `job job-${job.status}${job.mine ? ' job-mine' : ''}`, 'data-job': job.id },
      el('span', { class: 'job-name' }, job.name || job.id), ' ',
      el('span', { class: 'job-what' }, `${what}, ${spec.accuracy}`), ' ',
      bar, ' ',
      el('span', { class: 'job-status' }, `${job.status} · ${pr.done}/${pr.total}${pr.failed ? ` · ${pr.failed} failed` : ''}`
        + (job.status === 'running' && pr.fraction === 0 ? ` · starting${kernelsLoaded ? '' : ' (this server has not loaded its kernels yet: unless its disk cache holds them, the first run compiles them, up to a few minutes)'}…` : '')), ' ',
      el('a', { href: `${base}/${encodeURIComponent(job.id)}/results.csv`, download: `crackscope-${job.id}.csv` }, 'CSV'));
    const instant = (job.points || []).filter((p) => p.result && p.result.stop_reason === 'instant').length;
    if (instant) li.append(' ', el('span', { class: 'job-note' }, `${instant} point(s) ε0 ≥ εc stopped at once: not on the plot`));
    if (ACTIVE.has(job.status) && job.mine) {
      li.append(' ', el('button', {
        type: 'button', class: 'job-cancel',
        onclick: async () => {
          const c = await call(`/${encodeURIComponent(job.id)}`, { method: 'DELETE' });
          say(c.ok ? `Job ${job.id} cancelled.` : `Cancel failed: ${describeError(c.status, c.body)}`, c.ok ? 'ok' : 'error');
          await refresh();
        },
      }, 'Cancel'));
    }
    if (job.error) li.append(' ', el('span', { class: 'job-error' }, job.error));
    return li;
  }

  let timer = null;
  let stopped = false;
  let kernelsLoaded = true; // the server says (a cold server's first run compiles them)
  async function refresh() {
    try {
      const r = await call('?limit=10');
      if (!r.ok) {
        say(r.status === 404 || r.status === 503 ? 'No sweep jobs on this server.' : `Jobs: HTTP ${r.status}`, 'error');
        return false;
      }
      const jobs = r.body.items || [];
      kernelsLoaded = r.body.kernels_loaded !== false;
      // full views (points) of the jobs that may have something new to draw
      const full = await Promise.all(jobs.map(async (j) => {
        if (!plot() || (!ACTIVE.has(j.status) && j.progress.done === 0)) return j;
        const f = await call(`/${encodeURIComponent(j.id)}`);
        return f.ok ? f.body : j;
      }));
      full.forEach(plotJob);
      follow(full);
      list.replaceChildren(...(full.length ? full.map(row) : [el('li', { class: 'jobs-empty' }, 'No jobs from this browser yet.')]));
      return full.some((j) => ACTIVE.has(j.status));
    } catch (e) {
      say(`Jobs unavailable (${e.message}).`, 'error');
      return false;
    }
  }

  async function loop() {
    if (stopped) return;
    const active = await refresh();
    timer = setTimeout(loop, active ? 1000 : 5000);
  }
  await loop();
  return { refresh, stop: () => { stopped = true; clearTimeout(timer); } };
}
