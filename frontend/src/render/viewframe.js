// Which stretch of material the canvas shows.  Pure functions (tested in the browser).

// The lab view: a still stretch [c0, c0 + cols) of global columns inside the frame's
// coverage [cover0, cover0 + cover) (the simulated window, which moves with the tip).
// It stays put while the tip crosses it and jumps (tip back to LEFT of the width) once
// the tip passes RIGHT or the stretch leaves the coverage.  Its width is the requested
// span, or less: at a jump the stretch must reach no further ahead of the tip than the
// window does, so that it is still covered when the tip reaches RIGHT.
export const LEFT = 0.12;
export const RIGHT = 0.88;

export function labWindow(prev, { cover0, cover, tip, span }) {
  const end = cover0 + cover;
  if (prev && prev.c0 >= cover0 && prev.c0 + prev.cols <= end
      && tip >= prev.c0 && tip <= prev.c0 + RIGHT * prev.cols) {
    return prev;
  }
  const ahead = Math.max(8, end - tip);
  const cols = Math.max(8, Math.min(span, cover, Math.floor(ahead / (1 - LEFT))));
  const c0 = Math.min(Math.max(Math.round(tip - LEFT * cols), cover0), end - cols);
  return { c0, cols };
}

// 1, 2, 2.5, 5, 10, 20, 25, 50, 100 ... : the nice number nearest above x
export function niceStep(x) {
  const p = 10 ** Math.floor(Math.log10(Math.max(x, 1)));
  for (const m of [1, 2, 2.5, 5, 10]) if (m * p >= x) return Math.max(1, Math.round(m * p));
  return 10 * p;
}
