// Downloads: the canvas as PNG, the session's V–G points as CSV.
export function download(name, blob) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

export function exportCanvasPNG(canvas, name = 'crackscope.png') {
  canvas.toBlob((blob) => download(name, blob), 'image/png');
}

export function exportCSV(text, name = 'crackscope-points.csv') {
  download(name, new Blob([text], { type: 'text/csv' }));
}
