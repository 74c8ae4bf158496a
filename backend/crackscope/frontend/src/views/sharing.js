// A shared session seen from both ends.  The presenter's tab keeps the token the server
// issued with the share (sessionStorage: this tab only, gone with it) and brings it on every
// connection, so a reload or a dropped network takes the same run back; its panel shows the
// code large, a QR code of the link (drawn here, offline) and "End share".  A viewer is told
// when the presenter is reconnecting and, once the share ended, may type another code.
import qrcode from '../../vendor/qrcode.mjs';

const KEY = 'crackscope-presenter';
const LOOPBACK = ['127.0.0.1', 'localhost', '[::1]', '::1'];

export function presenterToken() {
  try { return JSON.parse(sessionStorage.getItem(KEY) || 'null'); } catch { return null; }
}
const keepToken = (code, token) => sessionStorage.setItem(KEY, JSON.stringify({ code, token }));
export const forgetToken = () => sessionStorage.removeItem(KEY);

// the socket's address, asked again at every (re)connection: with the token while there is
// one, and saying a presenter's page (it may take a slot kept for presenters)
export const presenterUrl = (base, present) => () => {
  const t = presenterToken();
  const query = [t && `presenter=${encodeURIComponent(t.token)}`, present() && 'present=1'].filter(Boolean);
  return query.length ? `${base}?${query.join('&')}` : base;
};

// the link viewers open: the server's LAN address when the presenter typed a loopback one
export function shareLink(m, loc = location) {
  const lan = LOOPBACK.includes(loc.hostname) && m.addresses && m.addresses.length ? m.addresses[0] : null;
  const host = lan ? `${lan}${loc.port ? `:${loc.port}` : ''}` : loc.host;
  return { href: `${loc.protocol}//${host}/?watch=${m.code}`, reachable: !LOOPBACK.includes(loc.hostname) || !!lan };
}

// the QR code of `text` on `canvas`, dark modules on white with the standard quiet zone
export function drawQR(canvas, text) {
  const qr = qrcode(0, 'M');
  qr.addData(text);
  qr.make();
  const n = qr.getModuleCount() + 8;
  const css = canvas.clientWidth || 200;
  const cell = Math.max(1, Math.floor((css * (window.devicePixelRatio || 1)) / n));
  canvas.width = canvas.height = cell * n;
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.fillStyle = '#000';
  for (let r = 0; r < n - 8; r++) for (let c = 0; c < n - 8; c++) if (qr.isDark(r, c)) ctx.fillRect((c + 4) * cell, (r + 4) * cell, cell, cell);
  return qr.getModuleCount();
}

const $ = (id) => document.getElementById(id);

// the presenter's side: the panel shown while shared, and the token kept meanwhile
export function mountSharePanel(socket, app, say) {
  const panel = $('share-panel');
  const show = (m) => {
    keepToken(m.code, m.token);
    app.shareCode = m.code;
    const link = shareLink(m);
    app.shareLink = link.href;
    $('share-code').textContent = m.code;
    $('share-link').textContent = link.href;
    $('share-note').textContent = link.reachable ? ''
      : 'This server listens on this computer only: start it with --host 0.0.0.0 (docs: classroom start) for other screens to reach it.';
    panel.hidden = false;
    document.body.classList.add('shared');
    $('share').hidden = true;
    app.qrModules = drawQR($('share-qr'), link.href);
  };
  let back = null; // the code a token took back on this connection
  socket.on('hello', (h) => { back = h.resumed; });
  socket.on('shared', (m) => {
    show(m);
    if (back === m.code) { say(`Back in shared session ${m.code}: the same run, its viewers still watching.`); return; }
    navigator.clipboard?.writeText(app.shareLink).catch(() => {});
    say(`Shared: code ${m.code}. Viewers open ${app.shareLink}`);
  });
  socket.on('unshared', (m) => {
    forgetToken();
    app.shareCode = null;
    panel.hidden = true;
    document.body.classList.remove('shared');
    $('share').hidden = false;
    say(`The shared session ${m.code} has ended; this run goes on here only.`);
  });
  $('end-share').addEventListener('click', () => socket.send({ type: 'end_share' }));
  $('share-hide').addEventListener('click', () => {
    const compact = panel.classList.toggle('compact');
    $('share-hide').textContent = compact ? 'Show QR' : 'Hide QR';
    if (!compact) drawQR($('share-qr'), app.shareLink);
  });
}

// the viewer's side: the presenter away and back, and a box for a new code once it ended
export function mountViewerNotes(socket, say, watchingLine) {
  socket.on('presenter', (m) => {
    if (m.state === 'away') {
      const minutes = m.grace_s ? ` (the run is kept for ${Math.round(m.grace_s / 60)} minutes)` : '';
      say(`The presenter is reconnecting${minutes}; this page goes on by itself.`, 'warn');
    } else say(watchingLine());
  });
  socket.on('ended', () => {
    $('watch-form').hidden = false;
    $('watch-code').focus();
  });
}
