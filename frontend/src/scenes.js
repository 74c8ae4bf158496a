// Classroom presets: pure data (the server holds the same set in crackscope/live.py).
// Parameters not named keep the paper's defaults (E=100, eta=80, eps_c=0.35, d=1, L=200).
export const PAPER = { E: 100, eta: 80, eps_c: 0.35, d: 1, L: 200, W: 1600, a0: 400, eps0: 0.2 };

export const SCENES = {
  slow: { label: 'Slow, parabolic tip (ε0 = 0.07)', params: { eps0: 0.07 },
    note: 'G/G0 = 0.04: a slow crack whose tip stays near-parabolic.' },
  mid: { label: 'Scaling regime (ε0 = 0.2)', params: { eps0: 0.2 },
    note: 'G/G0 = 0.33: in the middle of the V ∝ G regime.' },
  fast: { label: 'Fast, sharp tip (ε0 = 0.345)', params: { eps0: 0.345 },
    note: 'G/G0 = 0.97: the faces run parallel, about εc·d apart.' },
  arrest: { label: 'Below the lower bound: arrests', params: { L: 100, W: 800, a0: 200, eps0: 0.0429 },
    note: 'G/G0 = 1.5 d/L, below 2.4 d/L: the crack stops.' },
  upper: { label: 'At the upper bound (ε0 = 0.349)', params: { eps0: 0.349 },
    note: 'G/G0 = 0.994: V grows without bound as G/G0 → 1.' },
};
