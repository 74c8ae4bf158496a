// Which preset a run is: the one it started as (the server's `started.scene`), while its
// parameters are still that preset's; a change of ε0 or of a parameter away from it makes
// it custom ('').  The page starts presets by their parameters and names the preset.
export function presetStill(scenes, name, params) {
  const sc = name ? scenes[name] : null;
  if (!sc || !params) return '';
  const same = Object.entries(sc.params).every(([k, v]) => Math.abs(params[k] - v) <= 1e-9 * Math.abs(v));
  return same ? name : '';
}
