"""The compiled frame encoder against a plain numpy twin, and the lab view's columns."""

from __future__ import annotations

import math

import numpy as np
import pytest

from crackscope import kernels as K
from crackscope.observers.frames import (LAB_LEFT, LAB_RIGHT, QUANT_UINT16, STRAIN_BROKEN,
                                         STRAIN_SCALE, LabWindow, Viewport, decode_frame,
                                         encode_frame, encode_frames, shown_columns,
                                         size_bucket, grid_caps, PX_PER_CELL,
                                         MAX_FRAME_CELLS, STRAIN_OUTSIDE)
from crackscope.params import RunParams
from crackscope.stepper import Simulation, Window


def numpy_cells(sim, c0, c1, sx, rows):
    """The frame's grids by whole-array numpy operations (the encoder's first form)."""
    s, p = sim.state, sim.p
    u = s.u.astype(np.float64)
    nc, n1 = u.shape
    n = n1 - 1
    th = 1.0 / (p.eps_c * p.d)
    ug = u[c0:c1:sx][:, rows]
    u_scale = max(float(np.max(ug)), s.eps0 * n * p.d, 1e-30) / 65535.0
    ucode = np.rint(np.clip(ug, 0.0, None) / u_scale)
    ur = u[c0:c1]
    es = (ur[:, 1:] - ur[:, :-1]) * th
    cs = np.where(s.ws[1 + c0:1 + c1, :n] > 0,
                  np.rint(np.clip(es, 0.0, 1.0) * STRAIN_SCALE), STRAIN_BROKEN)
    cs = np.concatenate([cs, np.zeros((c1 - c0, 1))], axis=1)
    hi = min(c1 + 1, nc)
    eh = (u[c0 + 1:hi] - u[c0:hi - 1]) * th
    ch = np.where(s.wh[2 + c0:1 + hi] > 0, np.rint(np.clip(np.abs(eh), 0.0, 1.0) * STRAIN_SCALE),
                  STRAIN_BROKEN)
    if ch.shape[0] < c1 - c0:
        ch = np.concatenate([ch, np.zeros((c1 - c0 - ch.shape[0], n1))])
    starts = np.arange(0, c1 - c0, sx)
    cs = np.maximum.reduceat(np.maximum.reduceat(cs, starts, axis=0), rows, axis=1)
    ch = np.maximum.reduceat(np.maximum.reduceat(ch, starts, axis=0), rows, axis=1)
    return ucode, u_scale, cs, ch


@pytest.fixture(scope="module")
def cracked():
    """A running crack that has broken bonds (a few off its line too, by hand)."""
    p = RunParams(L=20, W=160, a0=40, eps0=0.3)
    sim = Simulation(p, window=Window(2.0, 1.0))
    sim.advance(max_steps=4000)
    s = sim.state
    s.ws[30, 3] = 0.0   # a stretch bond and a shear bond broken off the crack line
    s.wh[40, 15] = 0.0
    return sim


@pytest.mark.parametrize("vp", [
    Viewport(width=1000, height=1000, mode="window"),   # every bead: sx = sy = 1
    Viewport(width=37, height=9, mode="window"),        # coarse cells, a ragged last one
    Viewport(width=50, height=12, mode="tip", span=120),
    Viewport(width=64, height=30, mode="lab", span=16),  # inside the window
])
def test_compiled_cells_match_numpy(cracked, vp):
    f = decode_frame(encode_frame(cracked, vp, seq=3, quant=QUANT_UINT16))
    c0 = f["x0"] - f["win0"]
    c1 = c0 + (shown_columns(cracked, vp)[1] - shown_columns(cracked, vp)[0])
    ucode, u_scale, cs, ch = numpy_cells(cracked, c0, c1, f["sx"], f["rows"].astype(np.intp))
    assert f["gx"] == math.ceil((c1 - c0) / f["sx"]) and f["gx"] <= vp.width
    assert f["u_scale"] == pytest.approx(u_scale, rel=1e-6)
    assert np.max(np.abs(f["u"] / f["u_scale"] - ucode)) <= 1.0 + 1e-3
    # float32 strains may round the other way at a code's half: at most one code apart
    for got, want in ((f["stretch"], cs), (f["shear"], ch)):
        assert np.array_equal(got == STRAIN_BROKEN, want == STRAIN_BROKEN)
        assert np.max(np.abs(got.astype(int) - want.astype(int))) <= 1
    assert (f["stretch"] == STRAIN_BROKEN).sum() >= 1


def test_frames_shrink_with_the_canvas(cracked):
    sizes = [len(encode_frame(cracked, Viewport(width=w, height=h, mode="window"), seq=1))
             for w, h in ((1000, 1000), (30, 14), (10, 8))]
    assert sizes[0] > sizes[1] > sizes[2]


def test_lab_window_holds_still_then_jumps_by_most_of_its_width():
    lab = LabWindow()
    c0, cols = lab.columns(tip=300, span=240)
    assert cols == 240 and c0 == round(300 - LAB_LEFT * 240)
    for tip in range(300, int(c0 + LAB_RIGHT * cols) + 1, 7):   # the tip crosses it: still
        assert lab.columns(tip, 240) == (c0, cols)
    tip = int(c0 + LAB_RIGHT * cols) + 1
    later = lab.columns(tip, 240)
    assert later == (round(tip - LAB_LEFT * 240), 240) and lab.jumps == 1
    assert later[0] - c0 >= 0.9 * 240 - 1   # a jump moves the stretch by 0.9 of its width
    assert lab.columns(tip, 300)[1] == 300 and lab.jumps == 2  # a new width: a new stretch


def test_lab_frames_follow_the_stretch(cracked):
    lab = LabWindow()
    vp = Viewport(width=400, height=100, mode="lab", span=60)
    a = decode_frame(encode_frame(cracked, vp, seq=1, lab=lab))
    b = decode_frame(encode_frame(cracked, vp, seq=2, lab=lab))
    assert a["x0"] == b["x0"] == lab.c0 and a["gx"] == lab.cols == 60 and a["sx"] == 1
    tip = cracked.tip_count
    assert lab.c0 <= tip <= lab.c0 + LAB_RIGHT * 60
    assert int(cracked.state.ist[K.TIP]) - 1 + cracked.state.col_offset == tip


def test_a_lab_stretch_wider_than_the_window_shows_the_strip_outside_it(cracked):
    """Ahead of the window the stretch shows the strip as the window takes its columns in
    (homogeneous at eps0), behind it cells marked as no longer simulated; inside it the
    cells are the window's own."""
    s, p = cracked.state, cracked.p
    nc = s.u.shape[0]
    lab = LabWindow()
    lab.c0, lab.cols = s.col_offset - 40, nc + 100   # 40 columns behind, 60 ahead
    lab_vp = Viewport(width=2000, height=400, mode="lab", span=nc + 100)
    f = decode_frame(encode_frame(cracked, lab_vp, seq=1, lab=lab))
    w = decode_frame(encode_frame(cracked, Viewport(width=2000, height=400, mode="window"), seq=1))
    assert f["sx"] == w["sx"] == 1 and f["gx"] == nc + 100 and f["x0"] == s.col_offset - 40
    assert np.array_equal(f["rows"], w["rows"]) and f["u_scale"] == w["u_scale"]
    inside = slice(40, 40 + nc)
    for k in ("u", "stretch", "shear"):
        assert np.array_equal(f[k][inside], w[k]), k
    rows = f["rows"].astype(int)
    assert np.allclose(f["u"][40 + nc:], s.eps0 * p.d * rows, atol=f["u_scale"])
    code = round(s.eps0 / p.eps_c * STRAIN_SCALE)
    assert np.all(f["stretch"][40 + nc:, :-1] == code) and np.all(f["shear"][40 + nc:] == 0)
    assert np.all(f["stretch"][:40] == STRAIN_OUTSIDE) and np.all(f["shear"][:40] == STRAIN_OUTSIDE)
    assert np.all(w["stretch"] != STRAIN_OUTSIDE)  # no code of a simulated cell


def test_a_finer_cell_budget_is_asked_for_and_bounded():
    """cell_px = 1 (presenter mode): as many cells as the canvas has pixels, up to the
    columns and rows shown; never more than MAX_FRAME_CELLS however large the canvas."""
    assert grid_caps(501, 201, Viewport(width=640, height=272)) < (501, 201)   # the default budget
    assert grid_caps(501, 201, Viewport(width=640, height=272, cell_px=1)) == (501, 201)
    gx, gy = grid_caps(100_000, 8192, Viewport(width=8192, height=8192, cell_px=1))
    assert gx * gy <= MAX_FRAME_CELLS


def test_viewers_get_the_default_budget_whatever_the_presenters(cracked):
    fine = Viewport(width=40, height=12, mode="window", cell_px=1)
    bucket = size_bucket(40, 12)
    own, by_size = encode_frames(cracked, fine, [bucket], seq=1)
    default = encode_frame(cracked, Viewport(width=bucket[0], height=bucket[1], mode="window"), seq=1)
    assert by_size[bucket] == default
    own, viewer = decode_frame(own), decode_frame(default)
    assert own["gx"] * own["gy"] > viewer["gx"] * viewer["gy"]   # the presenter's is finer


def test_one_encoding_per_size_bucket(cracked):
    vp = Viewport(width=1000, height=1000, mode="window")
    own, sized = encode_frames(cracked, vp, {(1024, 1024), (64, 48), (16, 12)}, seq=4)
    assert sized[(1024, 1024)] is own  # the presenter's own bucket: its bytes again
    small = decode_frame(sized[(16, 12)])
    assert small["gx"] <= 16 and small["gy"] <= 12 and small["seq"] == 4
    assert len(sized[(16, 12)]) < len(sized[(64, 48)]) < len(own)
    assert size_bucket(1494, 605) == (1536, 768) and size_bucket(7, 3000) == (8, 3072)


@pytest.mark.parametrize("mode", ["lab", "window"])
def test_a_buckets_frame_has_the_cells_of_its_canvas(mode):
    """A viewer's frame (its canvas's size bucket) is as fine as the frame its own canvas
    would get: a laptop's whole picture is whole for a viewer too, not every other column."""
    sim = Simulation(RunParams(eps0=0.2), window=Window(2.0, 1.0))  # the paper's L = 200
    for w, h in [(922, 448), (930, 448), (1494, 605), (1100, 700), (375, 354), (1122, 1062)]:
        vp = Viewport(width=w, height=h, mode=mode, span=240)
        bw, bh = size_bucket(w, h)
        assert w <= bw <= 1.5 * w and h <= bh <= 1.5 * h
        own = decode_frame(encode_frame(sim, vp, seq=1))
        bucket = decode_frame(encode_frame(sim, vp.model_copy(update={"width": bw, "height": bh}), seq=1))
        assert bucket["sx"] <= own["sx"] and bucket["gy"] >= own["gy"], (w, h, own["sx"], bucket["sx"])


def test_a_frames_cells_follow_the_canvas_area():
    """Columns and rows within the canvas's device pixels, cells within its area / 8: a
    laptop's canvas keeps every bead of the default view, a phone's gets proportionally fewer."""
    laptop, phone = Viewport(width=922, height=448), Viewport(width=375, height=354)
    assert grid_caps(240, 201, laptop) == (240, 201)
    gx, gy = grid_caps(240, 201, phone)
    assert gx * gy <= 375 * 354 / PX_PER_CELL and gx <= 375 and gy <= 350
    assert gx / gy == pytest.approx(240 / 201, rel=0.03)  # both shrunk alike
    gx, gy = grid_caps(5000, 201, laptop)  # the whole window: the budget binds
    assert gx * gy <= 922 * 448 / PX_PER_CELL and gx * gy > 0.95 * 922 * 448 / PX_PER_CELL
    p = RunParams(L=200, W=800, a0=100, eps0=0.25)
    sim = Simulation(p, window=Window(2.0, 1.0))
    sizes = {}
    for vp in (Viewport(width=1494, height=605, mode="lab"), laptop, phone):
        f = decode_frame(data := encode_frame(sim, vp, seq=1, lab=LabWindow()))
        sizes[vp.width] = len(data)
        assert f["gx"] * f["gy"] <= max(240 * 203, vp.width * vp.height / PX_PER_CELL), vp
    assert sizes[1494] == sizes[922] > 2.5 * sizes[375]
