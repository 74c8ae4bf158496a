// Draws the deforming network from a decoded frame: beads displaced (times an
// exaggeration factor), bonds coloured by strain / eps_c, broken bonds and the
// crack layer marked.  Coarse frames are rasterised; fine ones drawn bond by bond.
import { STRAIN_BROKEN, STRAIN_SCALE } from '../protocol.js';
import { codeLut, cssColor } from './colormap.js';

const BG = 0xff17110d; // #0d1117 as little-endian RGBA
const BG_CSS = '#0d1117';
const BUCKETS = 16;

export class NetworkView {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.lut = codeLut(STRAIN_SCALE);
    this.exaggeration = 1;
    this.d = 1;
    this.frame = null;
    this.dirty = false;
    this.draws = 0;
    this.resize();
  }

  setLattice({ d }) { this.d = d; }
  setExaggeration(x) { this.exaggeration = x; this.dirty = true; }
  setFrame(f) { this.frame = f; this.dirty = true; }

  resize() {
    const dpr = window.devicePixelRatio || 1;
    const r = this.canvas.getBoundingClientRect();
    const w = Math.max(16, Math.round(r.width * dpr));
    const h = Math.max(16, Math.round(r.height * dpr));
    if (w !== this.canvas.width || h !== this.canvas.height) {
      this.canvas.width = w;
      this.canvas.height = h;
      this.dirty = true;
    }
    return { width: Math.max(8, Math.round(r.width)), height: Math.max(8, Math.round(r.height)) };
  }

  // map a bead (grid column c, lattice row j, displacement u) to canvas pixels
  geometry(f) {
    const W = this.canvas.width;
    const H = this.canvas.height;
    const pad = Math.round(0.03 * H);
    const X = this.exaggeration;
    const d = this.d;
    const top = f.n * d * (1 + X * f.eps0);
    const ky = (H - 2 * pad) / top;
    return {
      W, H, px: (c) => ((c + 0.5) * W) / f.gx,
      py: (j, u) => H - pad - (j * d + X * u) * ky,
    };
  }

  draw() {
    if (!this.dirty || !this.frame) return false;
    this.dirty = false;
    this.draws++;
    const f = this.frame;
    const g = this.geometry(f);
    const cellW = g.W / f.gx;
    const cellH = (g.H * 0.94) / f.n;
    if (f.sx === 1 && f.sy === 1 && cellW >= 7 && cellH >= 7) this.drawBonds(f, g);
    else this.drawRaster(f, g);
    this.drawOverlay(f, g);
    return true;
  }

  drawRaster(f, g) {
    const { W, H } = g;
    const img = this.ctx.createImageData(W, H);
    const px = new Uint32Array(img.data.buffer);
    px.fill(BG);
    const { gx, gy, u, rows, stretch, shear } = f;
    for (let c = 0; c < gx; c++) {
      const xa = Math.floor((c * W) / gx);
      const xb = Math.max(xa + 1, Math.floor(((c + 1) * W) / gx));
      const base = c * gy;
      let yLow = g.py(rows[0], u[base]);
      for (let r = 0; r < gy - 1; r++) {
        const yHigh = g.py(rows[r + 1], u[base + r + 1]);
        const code = stretch[base + r];
        if (code !== STRAIN_BROKEN) {
          const sh = shear[base + r];
          const k = sh !== STRAIN_BROKEN && sh > code ? sh : code;
          const colour = this.lut[k];
          const y0 = Math.max(0, Math.floor(yHigh));
          const y1 = Math.min(H, Math.ceil(yLow));
          for (let y = y0; y < y1; y++) px.fill(colour, y * W + xa, y * W + xb);
        }
        yLow = yHigh;
      }
    }
    this.ctx.putImageData(img, 0, 0);
  }

  drawBonds(f, g) {
    const ctx = this.ctx;
    const { gx, gy, u, rows, stretch, shear } = f;
    ctx.fillStyle = BG_CSS;
    ctx.fillRect(0, 0, g.W, g.H);
    const paths = Array.from({ length: BUCKETS }, () => new Path2D());
    const broken = new Path2D();
    const bucket = (code) => Math.min(BUCKETS - 1, Math.floor((code / STRAIN_SCALE) * BUCKETS));
    for (let c = 0; c < gx; c++) {
      const x = g.px(c);
      for (let r = 0; r < gy; r++) {
        const i = c * gy + r;
        const y = g.py(rows[r], u[i]);
        if (r < gy - 1) {
          const y2 = g.py(rows[r + 1], u[i + 1]);
          const p = stretch[i] === STRAIN_BROKEN ? broken : paths[bucket(stretch[i])];
          p.moveTo(x, y); p.lineTo(x, y2);
        }
        if (c < gx - 1) {
          const x2 = g.px(c + 1);
          const y2 = g.py(rows[r], u[i + gy]);
          const p = shear[i] === STRAIN_BROKEN ? broken : paths[bucket(shear[i])];
          p.moveTo(x, y); p.lineTo(x2, y2);
        }
      }
    }
    const cell = Math.min(g.W / gx, g.H / f.n);
    ctx.lineWidth = Math.max(1, cell * 0.18);
    paths.forEach((p, k) => { ctx.strokeStyle = cssColor((k + 0.5) / BUCKETS); ctx.stroke(p); });
    ctx.save();
    ctx.setLineDash([cell * 0.15, cell * 0.15]);
    ctx.lineWidth = Math.max(1, cell * 0.08);
    ctx.strokeStyle = 'rgba(255,90,90,0.55)';
    ctx.stroke(broken);
    ctx.restore();
    ctx.fillStyle = '#e6edf3';
    const rad = Math.max(1, cell * 0.12);
    for (let c = 0; c < gx; c++) {
      const x = g.px(c);
      for (let r = 0; r < gy; r++) {
        const y = g.py(rows[r], u[c * gy + r]);
        ctx.fillRect(x - rad, y - rad, 2 * rad, 2 * rad);
      }
    }
  }

  drawOverlay(f, g) {
    const ctx = this.ctx;
    const dpr = window.devicePixelRatio || 1;
    // crack layer ahead of the tip (reference height, midway between rows m and m+1)
    const ct = (f.tip - f.x0) / f.sx;
    const xt = ((ct + 0.5) * g.W) / f.gx;
    const iTip = Math.min(f.gx - 1, Math.max(0, Math.round(ct)));
    const rm = f.rows.indexOf(f.m);
    const yc = rm >= 0 ? (g.py(f.m, f.u[iTip * f.gy + rm]) + g.py(f.m + 1, f.u[iTip * f.gy + rm + 1])) / 2
      : g.H / 2;
    ctx.save();
    ctx.strokeStyle = 'rgba(255,255,255,0.7)';
    ctx.lineWidth = 1.5 * dpr;
    ctx.setLineDash([6 * dpr, 5 * dpr]);
    ctx.beginPath();
    ctx.moveTo(Math.max(0, xt), yc);
    ctx.lineTo(g.W, yc);
    ctx.stroke();
    ctx.setLineDash([]);
    if (xt >= 0 && xt <= g.W) {
      const s = 9 * dpr;
      ctx.fillStyle = '#ffffff';
      ctx.beginPath();
      ctx.moveTo(xt, yc); ctx.lineTo(xt - s, yc - s); ctx.lineTo(xt - s, yc + s); ctx.closePath();
      ctx.fill();
    }
    ctx.font = `${13 * dpr}px system-ui, sans-serif`;
    ctx.fillStyle = 'rgba(230,237,243,0.92)';
    const last = f.x0 + (f.gx - 1) * f.sx;
    const label = `columns ${f.x0}–${last}` + (f.sx > 1 ? ` (every ${f.sx})` : '') +
      ` · window ${f.win0}–${f.win0 + f.winNc - 1} · tip ${f.tip}`;
    ctx.fillText(label, 8 * dpr, 18 * dpr);
    ctx.restore();
  }
}
