// Pure helpers of the network view (the lab view's stretch is the server's: frames.LabWindow).

// 1, 2, 2.5, 5, 10, 20, 25, 50, 100 ... : the nice number nearest above x
export function niceStep(x) {
  const p = 10 ** Math.floor(Math.log10(Math.max(x, 1)));
  for (const m of [1, 2, 2.5, 5, 10]) if (m * p >= x) return Math.max(1, Math.round(m * p));
  return 10 * p;
}
