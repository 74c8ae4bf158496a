// Bond strain / eps_c -> colour: blue (relaxed) .. green .. yellow .. red (at threshold).
const STOPS = [
  [0.0, [48, 64, 122]], [0.35, [38, 140, 160]], [0.6, [47, 180, 110]],
  [0.82, [246, 215, 67]], [1.0, [232, 69, 60]],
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
