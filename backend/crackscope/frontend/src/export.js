// Downloads: the canvas as PNG (with its colour bar and read-outs), the V–G points as CSV.
import { cssColor } from './render/colormap.js';

export function download(name, blob) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

// the network picture over a strip: colour bar 0..1 of eps_c, then the lines of `caption`;
// as wide as the picture or its longest line (a narrow picture, presenter mode's, cuts none)
export function composeFigure(canvas, lines) {
  const W = canvas.width;
  const fs = Math.max(14, Math.round(W / 90));
  const font = `${fs}px system-ui, sans-serif`;
  const strip = Math.round(fs * (3.2 + 1.4 * lines.length));
  const barX = fs * 12;
  const barW = Math.min(W * 0.4, fs * 24);
  const out = document.createElement('canvas');
  const ctx = out.getContext('2d');
  ctx.font = font;
  const textRight = Math.max(barX + barW + fs * 6.5 + ctx.measureText('black gap = crack').width,
    ...lines.map((text) => fs * 0.6 + ctx.measureText(text).width));
  out.width = Math.max(W, Math.ceil(textRight + fs * 0.6)); out.height = canvas.height + strip;
  ctx.fillStyle = '#ffffff';
  ctx.fillRect(0, 0, out.width, out.height);
  ctx.drawImage(canvas, 0, 0);
  const y0 = canvas.height + fs * 0.8;
  for (let i = 0; i < barW; i++) { ctx.fillStyle = cssColor(i / barW); ctx.fillRect(barX + i, y0, 1, fs); }
  ctx.fillStyle = '#1b1f24';
  ctx.font = font;
  ctx.textBaseline = 'top';
  ctx.fillText('bond strain / εc', fs * 0.6, y0);
  ctx.fillText('0', barX - fs * 0.9, y0);
  ctx.fillText('1 (breaks)', barX + barW + fs * 0.4, y0);
  ctx.fillText('black gap = crack', barX + barW + fs * 6.5, y0);
  lines.forEach((text, i) => ctx.fillText(text, fs * 0.6, y0 + fs * (1.8 + 1.4 * i)));
  return out;
}

export function exportFigurePNG(canvas, lines, name = 'crackscope.png') {
  composeFigure(canvas, lines).toBlob((blob) => download(name, blob), 'image/png');
}

export function exportCSV(text, name = 'crackscope-points.csv') {
  download(name, new Blob([text], { type: 'text/csv' }));
}
