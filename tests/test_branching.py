"""Breaks that leave the crack tip behind: a ligament the tip passes, and a branch that
runs ahead of the tip further than a moving window can follow (docs/physics.md)."""

import numpy as np
import pytest

from crackscope import kernels as K
from crackscope.accuracy import PRESETS
from crackscope.lattice import reaches_the_crack
from crackscope.observers.tip import ligament_jumps
from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.stepper import Effects, Simulation, Window

P = RunParams(L=10, W=100, a0=20, eps0=0.2)
#: per-bond thresholds, all set to eps_c d below, so that one bond can be made weak
PER_BOND = Effects(disorder_width=0.01, disorder_seed=1)


def with_weak_bond(p, col, row, window=None):
    """A lattice whose only weak bond (threshold 1 % of eps0 d) is the stretch bond
    of global column ``col``, row ``row``: it breaks in the first step."""
    sim = Simulation(p, effects=PER_BOND, window=window)
    sim.state.ths[:] = sim.threshold
    sim.state.thh[:] = sim.threshold
    sim.state.ths[col + 1 - sim.state.col_offset, row] = 0.01 * p.eps0 * p.d
    return sim


def test_a_crack_layer_break_just_ahead_of_the_tip_takes_the_tip_past_a_ligament():
    m, tip0 = P.crack_row, P.crack_cols
    sim = with_weak_bond(P, tip0 + 2, m)
    sim.advance(max_steps=1)
    ev = sim.events()
    assert len(ev) == 1 and ev[0, K.EV_COL] == tip0 + 2
    assert sim.tip_count == tip0 + 3  # the two intact bonds tip0, tip0 + 1 are left behind
    assert sim.state.ws[tip0 + 1, m] == 1.0 and sim.state.ws[tip0 + 2, m] == 1.0
    t, first, broke = ligament_jumps(ev, tip0, m)
    assert list(first) == [tip0] and list(broke) == [tip0 + 2]


def test_a_crack_layer_break_far_ahead_leaves_the_tip_where_it_is():
    m, tip0 = P.crack_row, P.crack_cols
    sim = with_weak_bond(P, tip0 + K.LIGAMENT_MAX + 1, m)
    sim.advance(max_steps=1)
    assert len(sim.events()) == 1 and sim.tip_count == tip0
    assert not len(ligament_jumps(sim.events(), tip0, m)[0])


def test_a_branch_ahead_of_what_the_window_follows_stops_the_advance():
    """A crack along row m + 1, joined to the crack layer's tip by a broken shear bond
    and reaching half way to the window's far end, then weak bonds on to that end: a
    branch running ahead of the tip, which the window (it follows the tip) cannot
    follow.  The advance stops at the branch's first break that far ahead."""
    p = RunParams(L=10, W=400, a0=20, eps0=0.2)
    m, tip = p.crack_row, p.crack_cols + 1  # local column of the tip bond
    behind, ahead, chunk = Window().columns(p)
    line = behind + chunk + ahead // 2 + 1  # local column beyond which the window cannot follow
    sim = with_weak_bond(p, 0, 0, window=Window())
    sim.state.ths[1, 0] = sim.threshold
    edge = sim.state.nc
    sim.state.wh[tip, m + 1] = 0.0
    sim.state.ws[tip:line - 1, m + 1] = 0.0
    sim.state.ths[line - 1:edge + 1, m + 1] = 0.01 * p.eps0 * p.d
    assert sim.advance(max_steps=10) == K.STOP_AHEAD
    ev = sim.events()
    assert ev[:, K.EV_COL].max() < edge - 1 and sim.tip_count == p.crack_cols


def test_bonds_that_break_alone_ahead_of_the_tip_do_not_stop_it():
    p = RunParams(L=10, W=400, a0=20, eps0=0.2)
    edge = Simulation(p, window=Window()).state.nc - 1  # the window's last column
    row = p.crack_row + 3
    sim = with_weak_bond(p, edge - 1, row, window=Window())  # off the line, far ahead
    sim.state.ths[edge - 1, row] = 0.01 * p.eps0 * p.d  # and the bond on its left
    assert sim.advance(max_steps=10) == K.STOP_STEPS
    assert len(sim.events()) == 2 and sim.tip_count == p.crack_cols


def test_a_break_is_joined_to_the_crack_through_broken_bonds_only():
    p = RunParams(L=10, W=100, a0=20, eps0=0.2)
    s = Simulation(p).state
    m, tip = p.crack_row, p.crack_cols + 1
    far = tip + 10
    assert not reaches_the_crack(s, far, m + 1, 0, m)
    s.ws[tip:far + 1, m + 1] = 0.0  # a crack along row m + 1 from the tip column on
    assert not reaches_the_crack(s, far, m + 1, 0, m)  # not joined: the bonds between intact
    s.wh[tip, m + 1] = 0.0  # the shear bond between the crack layer's tip and row m + 1
    assert reaches_the_crack(s, far, m + 1, 0, m)
    assert reaches_the_crack(s, far + 1, m + 1, 1, m)  # a shear bond at the branch's end
    assert not reaches_the_crack(s, far, m + 3, 0, m)  # two rows away: intact bonds between


def test_a_break_near_the_tip_does_not_stop_the_advance():
    p = RunParams(L=10, W=400, a0=20, eps0=0.2)
    sim = with_weak_bond(p, p.crack_cols + 1, p.crack_row + 1, window=Window())
    assert sim.advance(max_steps=10) == K.STOP_STEPS
    assert len(sim.events()) == 1


def test_a_windowed_run_that_breaks_everywhere_is_shattered_not_cut_at_its_edge():
    """Thresholds down to 0.4 eps_c at eps0 = 0.6 eps_c: bonds break all over the strip
    at t = 0; the run says what broke and where instead of running into its edge."""
    p = RunParams(L=10, W=400, a0=20, eps0=0.21)
    r = run_point(p, PRESETS["standard"].with_(extrapolate=False),
                  effects=Effects(disorder_width=0.6, disorder_seed=5))
    assert r.stop_reason == "shattered"
    assert "broke off the crack line" in r.message and "rows" in r.message
    assert np.isnan(r.V)
