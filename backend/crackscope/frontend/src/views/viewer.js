// What a page watching a presenter's shared session shows: the presenter's run in its
// (disabled) controls, named as the preset only while its parameters are still its own.
import { headerLine } from './captions.js';
import { presetStill } from './presetlabel.js';

// `v`: the steady solver's V/V0 at the run's G, where known
export const watchingLine = (code, setup, scenes, v = null) => `Watching shared session ${code}: ${headerLine(setup, scenes[setup.scene], v)}`;

// the setup of the presenter's run just started (`started`)
export const watchedSetup = (setup, m, scenes) => ({ ...setup, ...m.params, acc: m.accuracy, scene: presetStill(scenes, m.scene, m.params) });

// the setup after the presenter's ε0 moved (a `stats` message), or null when it has not
export function followEps0(setup, started, s, scenes) {
  if (!(Math.abs(setup.eps0 - s.eps0) > 1e-7)) return null;
  return { ...setup, eps0: Number(s.eps0.toPrecision(6)), scene: presetStill(scenes, started.scene, { ...started.params, eps0: s.eps0 }) };
}

// the columns a viewer's canvas should take (the presenter's, at square cells) when a frame
// shows another number of them than `cols`; null when it does not
export function presenterColumns(f, cols) {
  const cover = f.gx * f.sx;
  return Math.abs(cover - cols) <= 0.02 * cover ? null : cover;
}
