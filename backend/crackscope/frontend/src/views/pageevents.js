// The page's own events: keys and the tab's visibility.

// keyboard: space plays/pauses, s steps, r resets, p presenter (not while typing in a field)
export function bindKeys(togglePresenter) {
  document.addEventListener('keydown', (e) => {
    const tag = (e.target.tagName || '').toLowerCase();
    if (['input', 'select', 'textarea', 'button'].includes(tag) || e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.key === ' ') { e.preventDefault(); document.getElementById('play').click(); }
    else if (e.key === 's') document.getElementById('step').click();
    else if (e.key === 'r') document.getElementById('reset').click();
    else if (e.key === 'p') togglePresenter();
  });
}

// a hidden tab pauses its run and picks it up again when shown; not a shared run: the
// presenter's slides in another tab must not stop what the class watches
export function pauseWhileHidden(socket, play, shared = () => false) {
  let resumeOnShow = false;
  document.addEventListener('visibilitychange', () => {
    if (document.hidden && play.state === 'running' && !shared()) {
      resumeOnShow = true;
      socket.send({ type: 'pause' });
      play.request('paused');
    } else if (!document.hidden && resumeOnShow) {
      resumeOnShow = false;
      socket.send({ type: 'resume' });
      play.request('running');
    }
  });
}

// the high-contrast theme, kept for this browser
export function bindContrast(button = document.getElementById('contrast')) {
  const apply = (on) => {
    document.documentElement.classList.toggle('contrast', on);
    button.setAttribute('aria-pressed', String(on));
    try { localStorage.setItem('crackscope-contrast', on ? '1' : ''); } catch { /* private mode */ }
  };
  let stored = '';
  try { stored = localStorage.getItem('crackscope-contrast') || ''; } catch { /* private mode */ }
  apply(stored === '1');
  button.addEventListener('click', () => apply(!document.documentElement.classList.contains('contrast')));
}
