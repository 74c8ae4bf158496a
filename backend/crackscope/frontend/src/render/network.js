// Draws the deforming network from a decoded frame: beads displaced (times an
// exaggeration factor), bonds coloured by strain / eps_c, broken bonds as gaps,
// material tracer columns and the tip.  Coarse views are rasterised; fine ones
// (zoomed in until a cell is 7 device pixels) drawn bead by bead and bond by bond.
//
// View modes: 'lab' keeps a stretch of material still while the tip crosses it and
// jumps ahead when the tip nears the right edge (the server picks the stretch and
// sends only it); 'tip' follows the tip (tracer columns stream past); 'window' shows
// the whole simulated window.  The lab view's stretch may reach past the window: ahead
// of it the strip as the window takes it in, behind it grey (no longer simulated).
import { STRAIN_BROKEN, STRAIN_OUTSIDE, STRAIN_SCALE } from '../protocol.js';
import { codeLut, cssColor } from './colormap.js';
import { niceStep, canvasRatio } from './viewframe.js';


const BG = 0xff17110d; // #0d1117 as little-endian RGBA
const BG_CSS = '#0d1117';
const OUTSIDE = 0xff4a4440; // #40444a: behind the simulated window
const OUTSIDE_CSS = '#40444a';
const BUCKETS = 16;
const BOND_PX = 7; // device pixels per cell from which beads and bonds are drawn

export class NetworkView {
  constructor(canvas) {
    this.canvas = canvas;
    // opaque: every pixel is drawn each frame, so the compositor need not blend it
    this.ctx = canvas.getContext('2d', { alpha: false });
    this.lut = codeLut(STRAIN_SCALE);
    this.lut[STRAIN_OUTSIDE] = OUTSIDE;
    this.exaggeration = 1;
    this.zoom = 1;
    this.mode = 'lab';
    this.span = 240;
    this.d = 1;
    this.frame = null;
    this.lab = null; // {c0, cols}: the still stretch of the lab view
    this.dirty = false;
    this.draws = 0;      // canvas redraws
    this.newDraws = 0;   // redraws showing a frame not drawn before
    this.jumps = 0;      // lab-view re-centrings
    this.lastDrawnSeq = -1;
    this.bondMode = false;
    this.resize();
  }

  setLattice({ d }) { this.d = d; this.lab = null; }
  setExaggeration(x) { this.exaggeration = x; this.dirty = true; }
  setView({ mode, span, zoom }) {
    this.mode = mode; this.span = span; this.zoom = zoom || 1;
    this.lab = null;
    this.dirty = true;
  }
  clear() { this.frame = null; this.drawnFrame = null; this.lab = null; this.dirty = true; this.ctx.fillStyle = BG_CSS;
    this.ctx.fillRect(0, 0, this.canvas.width, this.canvas.height); }
  setFrame(f) { this.frame = f; this.dirty = true; }

  // canvas lettering in device pixels: the page's type (larger in presenter mode and on
  // wide screens) times the device pixel ratio (read at each resize)
  letterPx(css) { return css * this.letterScale; }

  resize() {
    const dpr = canvasRatio();
    this.letterScale = ((parseFloat(getComputedStyle(document.documentElement).fontSize) || 16) / 16) * dpr;
    const r = this.canvas.getBoundingClientRect();
    const w = Math.max(16, Math.round(r.width * dpr));
    const h = Math.max(16, Math.round(r.height * dpr));
    if (w !== this.canvas.width || h !== this.canvas.height) {
      this.canvas.width = w;
      this.canvas.height = h;
      this.ctx.fillStyle = BG_CSS; // an opaque canvas starts black
      this.ctx.fillRect(0, 0, w, h);
      this.dirty = true;
    }
    return { width: Math.max(8, Math.round(r.width)), height: Math.max(8, Math.round(r.height)) };
  }

  // the global columns shown: [c0, c0 + cols)
  columns(f) {
    const cover0 = f.x0;
    const cover = f.gx * f.sx;
    if (this.mode === 'lab') { // the server's still stretch: it jumps when x0 does
      if (this.lab && cover0 !== this.lab.c0) this.jumps++;
      this.lab = { c0: cover0, cols: cover };
      return this.lab;
    }
    if (this.mode === 'tip' || this.zoom <= 1) return { c0: cover0, cols: cover }; // the server picked the columns
    const cols = Math.max(8, cover / this.zoom);
    return { c0: Math.min(Math.max(f.tip - 0.6 * cols, cover0), cover0 + cover - cols), cols };
  }

  // map a bead (global column g, lattice row j, displacement u) to canvas pixels
  geometry(f) {
    const W = this.canvas.width;
    const H = this.canvas.height;
    const X = this.exaggeration;
    const d = this.d;
    const top = f.n * d * (1 + X * f.eps0);
    const half = top / (2 * this.zoom);
    const mid = this.zoom > 1 ? (f.m + 0.5) * d * (1 + X * f.eps0) : top / 2;
    const pad = this.zoom > 1 ? 0 : Math.round(0.03 * H);
    const ky = (H - 2 * pad) / (2 * half);
    const { c0, cols } = this.columns(f);
    const kx = W / cols;
    return {
      W, H, c0, cols, kx, ky, X,
      px: (g) => (g - c0) * kx,
      py: (j, u) => H - pad - (j * d + X * u - (mid - half)) * ky,
    };
  }

  draw() {
    if (!this.dirty || !this.frame) return false;
    this.dirty = false;
    this.draws++;
    const f = this.frame;
    if (f.seq !== this.lastDrawnSeq) { this.newDraws++; this.lastDrawnSeq = f.seq; }
    const g = this.geometry(f);
    this.drawnFrame = f;
    this.lastGeom = g;
    const cellW = g.kx * f.sx;
    const cellH = g.ky * this.d;
    this.bondMode = f.sx === 1 && f.sy === 1 && cellW >= BOND_PX && cellH >= BOND_PX;
    if (this.bondMode) this.drawBonds(f, g);
    else this.drawRaster(f, g);
    this.drawTracers(f, g);
    this.drawOverlay(f, g);
    return true;
  }

  // grid columns [ca, cb) of the frame that fall in the view
  visibleCells(f, g) {
    const ca = Math.max(0, Math.floor((g.c0 - f.x0) / f.sx) - 1);
    const cb = Math.min(f.gx, Math.ceil((g.c0 + g.cols - f.x0) / f.sx) + 1);
    return [ca, cb];
  }

  // one image pixel per frame column, as tall as the canvas, stretched across it
  drawRaster(f, g) {
    const { W, H } = g;
    const [ca, cb] = this.visibleCells(f, g);
    const w = Math.max(1, cb - ca);
    if (!this.raster || this.raster.width !== w || this.raster.height !== H) {
      this.raster = document.createElement('canvas');
      this.raster.width = w;
      this.raster.height = H;
      this.rasterCtx = this.raster.getContext('2d');
      this.rasterImg = this.rasterCtx.createImageData(w, H);
      this.rasterPx = new Uint32Array(this.rasterImg.data.buffer);
    }
    const px = this.rasterPx;
    px.fill(BG);
    const { gy, u, rows, stretch, shear } = f;
    for (let c = ca; c < cb; c++) {
      const col = c - ca;
      const base = c * gy;
      let yLow = g.py(rows[0], u[base]);
      for (let r = 0; r < gy - 1; r++) {
        const yHigh = g.py(rows[r + 1], u[base + r + 1]);
        const code = stretch[base + r];
        if (code !== STRAIN_BROKEN && yLow > 0 && yHigh < H) {
          const sh = shear[base + r];
          const colour = this.lut[sh !== STRAIN_BROKEN && sh > code ? sh : code];
          const y1 = Math.min(H, Math.ceil(yLow));
          for (let y = Math.max(0, Math.floor(yHigh)); y < y1; y++) px[y * w + col] = colour;
        }
        yLow = yHigh;
      }
    }
    this.rasterCtx.putImageData(this.rasterImg, 0, 0);
    const ctx = this.ctx;
    const xa = g.px(f.x0 + ca * f.sx);
    const xb = g.px(f.x0 + cb * f.sx);
    ctx.fillStyle = BG_CSS; // only what the raster leaves uncovered (its edge pixels included)
    if (xa > 0) ctx.fillRect(0, 0, Math.ceil(xa), H);
    if (xb < W) ctx.fillRect(Math.floor(xb), 0, W - Math.floor(xb), H);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(this.raster, 0, 0, w, H, xa, 0, xb - xa, H);
  }

  drawBonds(f, g) {
    const ctx = this.ctx;
    const { gy, u, rows, stretch, shear } = f;
    ctx.fillStyle = BG_CSS;
    ctx.fillRect(0, 0, g.W, g.H);
    const paths = Array.from({ length: BUCKETS }, () => new Path2D());
    const broken = new Path2D();
    const bucket = (code) => Math.min(BUCKETS - 1, Math.floor((code / STRAIN_SCALE) * BUCKETS));
    const [cv, cb] = this.visibleCells(f, g);
    let ca = cv; // cells behind the simulated window: a grey block, no beads or bonds
    while (ca < cb && stretch[ca * gy] === STRAIN_OUTSIDE) ca++;
    if (ca > cv) { ctx.fillStyle = OUTSIDE_CSS; ctx.fillRect(0, 0, g.px(f.x0 + ca * f.sx), g.H); }
    const visible = (y) => y > -g.ky && y < g.H + g.ky;
    for (let c = ca; c < cb; c++) {
      const x = g.px(f.x0 + c + 0.5);
      for (let r = 0; r < gy; r++) {
        const i = c * gy + r;
        const y = g.py(rows[r], u[i]);
        if (!visible(y)) continue;
        if (r < gy - 1) {
          const y2 = g.py(rows[r + 1], u[i + 1]);
          const p = stretch[i] === STRAIN_BROKEN ? broken : paths[bucket(stretch[i])];
          p.moveTo(x, y); p.lineTo(x, y2);
        }
        if (c < cb - 1) {
          const x2 = g.px(f.x0 + c + 1.5);
          const y2 = g.py(rows[r], u[i + gy]);
          const p = shear[i] === STRAIN_BROKEN ? broken : paths[bucket(shear[i])];
          p.moveTo(x, y); p.lineTo(x2, y2);
        }
      }
    }
    const cell = Math.min(g.kx, g.ky * this.d);
    ctx.lineWidth = Math.max(1.5, cell * 0.14);
    paths.forEach((p, k) => { ctx.strokeStyle = cssColor((k + 0.5) / BUCKETS); ctx.stroke(p); });
    ctx.save();
    ctx.setLineDash([cell * 0.12, cell * 0.12]);
    ctx.lineWidth = Math.max(1, cell * 0.05);
    ctx.strokeStyle = 'rgba(255,90,90,0.5)';
    ctx.stroke(broken);
    ctx.restore();
    ctx.fillStyle = '#e6edf3';
    const rad = Math.max(1.5, cell * 0.1);
    for (let c = ca; c < cb; c++) {
      const x = g.px(f.x0 + c + 0.5);
      for (let r = 0; r < gy; r++) {
        const y = g.py(rows[r], u[c * gy + r]);
        if (visible(y)) { ctx.beginPath(); ctx.arc(x, y, rad, 0, 2 * Math.PI); ctx.fill(); }
      }
    }
  }

  // material columns every `step` sites, drawn through the displaced beads:
  // they stay with the lattice, so in the tip view they stream past
  drawTracers(f, g) {
    const ctx = this.ctx;
    const dpr = canvasRatio();
    const step = niceStep(g.cols / 8);
    this.tracerStep = step;
    ctx.save();
    ctx.strokeStyle = 'rgba(255,255,255,0.38)';
    ctx.lineWidth = 1.5 * dpr;
    ctx.fillStyle = 'rgba(230,237,243,0.9)';
    ctx.font = `${this.letterPx(12)}px system-ui, sans-serif`;
    ctx.textAlign = 'center';
    const edge = 2 * dpr;
    this.columnLabels = []; // [text, left, right] in device pixels, as drawn
    for (let gcol = Math.ceil(g.c0 / step) * step; gcol < g.c0 + g.cols; gcol += step) {
      const c = Math.round((gcol - f.x0) / f.sx);
      if (c < 0 || c >= f.gx) continue;
      const x = g.px(gcol + 0.5);
      ctx.beginPath();
      if (this.bondMode) { // beads are drawn: mark the column at the edges, keep its bonds clear
        const tick = 10 * dpr;
        ctx.moveTo(x, 0); ctx.lineTo(x, tick); ctx.moveTo(x, g.H - 18 * dpr - tick); ctx.lineTo(x, g.H - 18 * dpr);
      } else {
        for (let r = 0; r < f.gy; r++) {
          const y = g.py(f.rows[r], f.u[c * f.gy + r]);
          if (r === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
        }
      }
      ctx.stroke();
      const text = String(gcol);
      const half = ctx.measureText(text).width / 2;
      if (x - half >= edge && x + half <= g.W - edge) { // whole or not at all
        ctx.fillText(text, x, g.H - 4 * dpr);
        this.columnLabels.push([text, x - half, x + half]);
      }
    }
    ctx.restore();
  }

  drawOverlay(f, g) {
    const ctx = this.ctx;
    const dpr = canvasRatio();
    // crack layer, midway between rows m and m+1 at the tip column
    const ct = Math.min(f.gx - 1, Math.max(0, Math.round((f.tip - f.x0) / f.sx)));
    const xt = g.px(f.tip + 0.5);
    const rm = f.rows.indexOf(f.m);
    const yc = rm >= 0 ? (g.py(f.m, f.u[ct * f.gy + rm]) + g.py(f.m + 1, f.u[ct * f.gy + rm + 1])) / 2
      : g.H / 2;
    ctx.save();
    if (!this.bondMode) { // the path ahead (hidden when bonds are drawn: it would cover them)
      ctx.strokeStyle = 'rgba(255,255,255,0.45)';
      ctx.lineWidth = 1 * dpr;
      ctx.setLineDash([5 * dpr, 6 * dpr]);
      ctx.beginPath();
      ctx.moveTo(Math.max(0, xt), yc);
      ctx.lineTo(g.W, yc);
      ctx.stroke();
      ctx.setLineDash([]);
    }
    if (this.mode === 'lab') { // the simulated window's edges: the lab stretch may reach past them
      ctx.strokeStyle = 'rgba(255,196,80,0.75)';
      ctx.lineWidth = 1.5 * dpr;
      ctx.setLineDash([3 * dpr, 5 * dpr]);
      for (const edge of [f.win0, f.win0 + f.winNc]) {
        const x = g.px(edge);
        if (x > 1 && x < g.W - 1) { ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, g.H); ctx.stroke(); }
      }
      ctx.setLineDash([]);
      const grey = g.px(f.win0); // what the grey block behind the window is, where it fits
      ctx.font = `${this.letterPx(12)}px system-ui, sans-serif`;
      const text = 'behind the simulated window';
      if (grey - 16 * dpr > ctx.measureText(text).width) {
        ctx.fillStyle = 'rgba(230,237,243,0.85)';
        ctx.textAlign = 'center';
        ctx.fillText(text, grey / 2, g.H * 0.25);
        ctx.textAlign = 'start';
      }
    }
    if (xt >= 0 && xt <= g.W) { // carets above and below the tip, clear of its bond
      const s = 8 * dpr;
      const gap = Math.max(6 * dpr, 0.9 * g.ky * this.d);
      ctx.fillStyle = '#ffffff';
      ctx.strokeStyle = '#0d1117';
      ctx.lineWidth = 1.5 * dpr;
      for (const dir of [-1, 1]) {
        const y0 = yc + dir * gap;
        ctx.beginPath();
        ctx.moveTo(xt, y0); ctx.lineTo(xt - s, y0 + dir * 1.6 * s); ctx.lineTo(xt + s, y0 + dir * 1.6 * s);
        ctx.closePath(); ctx.stroke(); ctx.fill();
      }
    }
    const size = this.letterPx(13);
    ctx.font = `${size}px system-ui, sans-serif`;
    ctx.fillStyle = 'rgba(230,237,243,0.92)';
    const a = Math.round(g.c0);
    const label = `columns ${a}–${Math.round(g.c0 + g.cols) - 1}` + (f.sx > 1 ? ` (every ${f.sx})` : '') +
      ` · tip at column ${f.tip}` + (this.zoom > 1 ? ` · zoom ×${this.zoom}` : '');
    ctx.fillText(label, 8 * dpr, 5 * dpr + size);
    this.label = label; // as drawn (the PNG's read-outs name the same instant)
    ctx.restore();
  }
}
