// Bond strain / eps_c -> colour: viridis (from 0.08 of its range, so that relaxed bonds stand
// out from the black crack): purple (relaxed) .. blue .. green .. yellow (at threshold).  Its
// lightness rises steadily and no two of its colours differ by red against green only, so a
// colour-blind viewer and a washed-out projector read the same order.
export const STOPS = [
  [0, [72, 29, 111]], [0.125, [66, 65, 134]], [0.25, [51, 98, 141]], [0.375, [39, 126, 142]],
  [0.5, [31, 154, 138]], [0.625, [49, 181, 123]], [0.75, [105, 205, 91]], [0.875, [178, 221, 45]],
  [1, [253, 231, 37]],
];

export function strainColor(s) {
  const x = Math.min(Math.max(s, 0), 1);
  for (let i = 1; i < STOPS.length; i++) {
    const [x1, c1] = STOPS[i];
    const [x0, c0] = STOPS[i - 1];
    if (x <= x1) {
      const f = (x - x0) / (x1 - x0);
      return c0.map((v, k) => Math.round(v + f * (c1[k] - v)));
    }
  }
  return STOPS[STOPS.length - 1][1];
}

// 256-entry lookup of the frame's strain codes (0..250 = 0..1 eps_c), packed RGBA (little endian).
export function codeLut(scale = 250) {
  const lut = new Uint32Array(256);
  for (let c = 0; c < 256; c++) {
    const [r, g, b] = strainColor(c / scale);
    lut[c] = (255 << 24) | (b << 16) | (g << 8) | r;
  }
  return lut;
}

export function cssColor(s) {
  const [r, g, b] = strainColor(s);
  return `rgb(${r},${g},${b})`;
}

export function gradientCss() {
  const parts = [];
  for (let i = 0; i <= 10; i++) parts.push(`${cssColor(i / 10)} ${i * 10}%`);
  return `linear-gradient(to right, ${parts.join(', ')})`;
}
