"""The page's frame decoder (``crackscope/frontend/src/protocol.js``) pinned to the server's
frame layout (``observers/frames.py``): its constants are the server's, and Node running the
page's own ``decodeFrame`` on frames the server encoded reads what ``decode_frame`` reads."""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from crackscope.observers import frames as F
from crackscope.params import RunParams
from crackscope.settings import FRONTEND_DIR
from crackscope.stepper import Simulation, Window

PROTOCOL_JS = FRONTEND_DIR / "src" / "protocol.js"

DECODE = r"""
import { readFileSync } from 'node:fs';
import { decodeFrame } from '%s';
const out = [];
for (const path of process.argv.slice(2)) {
  const b = readFileSync(path);
  const f = decodeFrame(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
  const sum = (a) => Array.from(a).reduce((s, v) => s + v, 0);
  out.push({ seq: f.seq, t: f.t, eps0: f.eps0, x0: f.x0, tip: f.tip, win0: f.win0,
             win_nc: f.winNc, gx: f.gx, gy: f.gy, sx: f.sx, sy: f.sy, n: f.n, m: f.m,
             flags: f.flags, quant: f.quant, u_scale: f.uScale, u: sum(f.u),
             rows: Array.from(f.rows), stretch: sum(f.stretch), shear: sum(f.shear) });
}
console.log(JSON.stringify(out));
"""


def js_constant(name: str) -> str:
    m = re.search(rf"export const {name} = ([^;]+);", PROTOCOL_JS.read_text())
    assert m, f"protocol.js has no {name}"
    return m.group(1).strip()


def test_the_page_s_constants_are_the_server_s():
    assert int(js_constant("HEADER_SIZE")) == F.FRAME_HEADER_SIZE
    assert int(js_constant("STRAIN_SCALE")) == F.STRAIN_SCALE
    assert int(js_constant("STRAIN_BROKEN")) == F.STRAIN_BROKEN
    assert int(js_constant("STRAIN_OUTSIDE")) == F.STRAIN_OUTSIDE
    assert int(js_constant("FLAG_PAUSED")) == F.FLAG_PAUSED
    assert int(js_constant("FLAG_ARRESTED")) == F.FLAG_ARRESTED
    assert f"'{F.FRAME_MAGIC.decode()}'" in PROTOCOL_JS.read_text()


@pytest.mark.skipif(shutil.which("node") is None, reason="needs Node to run protocol.js")
def test_the_page_decodes_what_the_server_encodes(tmp_path):
    p = RunParams(L=20, W=200, a0=40, eps0=0.25)
    sim = Simulation(p, window=Window())
    sim.advance(max_steps=4000)
    frames = {"uint16": F.encode_frame(sim, F.Viewport(width=300, height=60), seq=7,
                                       flags=F.FLAG_PAUSED),
              "float32": F.encode_frame(sim, F.Viewport(width=120, height=40, mode="window"),
                                        seq=2**32 + 3, flags=F.FLAG_ARRESTED,
                                        quant=F.QUANT_FLOAT32)}
    paths = []
    for name, data in frames.items():
        paths.append(tmp_path / f"{name}.bin")
        paths[-1].write_bytes(data)
    script = tmp_path / "decode.mjs"
    script.write_text(DECODE % PROTOCOL_JS.as_uri())
    out = subprocess.run(["node", str(script), *map(str, paths)], capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    for data, page in zip(frames.values(), json.loads(out.stdout)):
        server = F.decode_frame(data)
        for key in ("x0", "tip", "win0", "win_nc", "gx", "gy", "sx", "sy", "n", "m",
                    "flags", "quant"):
            assert page[key] == server[key], key
        assert page["seq"] == server["seq"] and page["t"] == server["t"]
        assert page["eps0"] == pytest.approx(server["eps0"], rel=1e-7)
        assert page["u_scale"] == pytest.approx(server["u_scale"], rel=1e-7)
        assert page["rows"] == server["rows"].tolist()
        assert page["stretch"] == int(server["stretch"].sum())
        assert page["shear"] == int(server["shear"].sum())
        assert page["u"] == pytest.approx(float(np.sum(server["u"], dtype=np.float64)),
                                          rel=1e-5)
    assert [m["quant"] for m in json.loads(out.stdout)] == [F.QUANT_UINT16, F.QUANT_FLOAT32]
