// Sweep-jobs panel hook: mountJobsPanel(container, api).  A minimal working
// panel (lists /api/jobs when the server has the jobs router); the jobs
// owner replaces it with the full one.
export async function mountJobsPanel(container, api = { base: '/api/jobs' }) {
  const h = document.createElement('h2');
  h.textContent = 'Sweep jobs';
  const body = document.createElement('div');
  const refresh = document.createElement('button');
  refresh.type = 'button';
  refresh.textContent = 'Refresh jobs';
  container.replaceChildren(h, body, refresh);
  async function load() {
    if (api.available === false) { body.textContent = 'No sweep jobs on this server.'; return; }
    try {
      const r = await fetch(api.base, { headers: { Accept: 'application/json' } });
      if (!r.ok) { body.textContent = r.status === 404 ? 'No sweep jobs on this server.' : `Jobs: HTTP ${r.status}`; return; }
      const data = await r.json();
      const jobs = Array.isArray(data) ? data : data.jobs || data.items || [];
      if (!jobs.length) { body.textContent = 'No jobs yet.'; return; }
      const ul = document.createElement('ul');
      for (const j of jobs) {
        const li = document.createElement('li');
        li.textContent = `${j.id ?? j.job_id ?? '?'} · ${j.status ?? ''}`;
        ul.appendChild(li);
      }
      body.replaceChildren(ul);
    } catch (e) {
      body.textContent = `Jobs unavailable (${e.message}).`;
    }
  }
  refresh.addEventListener('click', load);
  await load();
}
