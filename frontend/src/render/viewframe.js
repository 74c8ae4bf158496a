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
