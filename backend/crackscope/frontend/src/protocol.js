// Binary frame layout: see backend/crackscope/api/schemas.py (FRAME_HEADER "<4sIdfiiiiHHHHHHHHf").
export const HEADER_SIZE = 56;
export const STRAIN_SCALE = 250;
export const STRAIN_BROKEN = 255;
export const STRAIN_OUTSIDE = 254; // a cell behind the simulated window (the lab view's stretch)
export const FLAG_PAUSED = 1;
export const FLAG_ARRESTED = 2;

export function decodeFrame(buf) {
  const dv = new DataView(buf);
  const magic = String.fromCharCode(dv.getUint8(0), dv.getUint8(1), dv.getUint8(2), dv.getUint8(3));
  if (magic !== 'CSF1') throw new Error(`bad frame magic ${magic}`);
  const f = {
    seq: dv.getUint32(4, true), t: dv.getFloat64(8, true), eps0: dv.getFloat32(16, true),
    x0: dv.getInt32(20, true), tip: dv.getInt32(24, true), win0: dv.getInt32(28, true),
    winNc: dv.getInt32(32, true), gx: dv.getUint16(36, true), gy: dv.getUint16(38, true),
    sx: dv.getUint16(40, true), sy: dv.getUint16(42, true), n: dv.getUint16(44, true),
    m: dv.getUint16(46, true), flags: dv.getUint16(48, true), quant: dv.getUint16(50, true),
    uScale: dv.getFloat32(52, true), bytes: buf.byteLength,
  };
  const cells = f.gx * f.gy;
  let o = HEADER_SIZE;
  if (f.quant === 1) { // uint16 codes, u = code * uScale
    const q = new Uint16Array(buf, o, cells);
    f.u = new Float32Array(cells);
    for (let i = 0; i < cells; i++) f.u[i] = q[i] * f.uScale;
    o += 2 * cells;
  } else {
    f.u = new Float32Array(buf, o, cells); o += 4 * cells;
  }
  f.rows = new Uint16Array(buf, o, f.gy); o += 2 * f.gy;
  f.stretch = new Uint8Array(buf, o, cells); o += cells;
  f.shear = new Uint8Array(buf, o, cells);
  return f;
}
