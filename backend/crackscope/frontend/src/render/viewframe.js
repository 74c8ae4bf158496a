// Pure helpers of the network view (the lab view's stretch is the server's: frames.LabWindow).

// 1, 2, 2.5, 5, 10, 20, 25, 50, 100 ... : the nice number nearest above x
export function niceStep(x) {
  const p = 10 ** Math.floor(Math.log10(Math.max(x, 1)));
  for (const m of [1, 2, 2.5, 5, 10]) if (m * p >= x) return Math.max(1, Math.round(m * p));
  return 10 * p;
}

// device pixels per CSS pixel of the canvas: the screen's, at most MAX_RATIO (a phone at 3
// draws 2.25 times the pixels of 2 for a picture whose cells are 4 or more pixels wide at 2)
export const MAX_RATIO = 2;
export const canvasRatio = () => Math.min(window.devicePixelRatio || 1, MAX_RATIO);

// a watched session's view, read from two of its frames (a viewer is not told its
// presenter's): the whole window when a frame covers it; 'tip' when the stretch moved with
// the tip, 'lab' when it stayed put while the tip moved; null while that cannot be told
export function viewOfFrames(f, prev) {
  if (f.x0 <= f.win0 && f.gx * f.sx >= f.winNc - f.sx) return 'window';
  if (!prev || prev.tip === f.tip) return null;
  if (f.x0 === prev.x0) return 'lab';
  return f.x0 - prev.x0 === f.tip - prev.tip ? 'tip' : null;
}
