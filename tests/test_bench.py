"""``crackscope bench``'s harness: the C loop it compares with is built, run and read
back as a child process, and the table holds every mode and dtype (the figures
themselves are measurements, printed by ``crackscope bench --table``)."""

from __future__ import annotations

import shutil

import pytest

from crackscope.anchor import AnchorUnavailable, build_anchor
from crackscope.bench import MODES, anchor_table, table_report
from crackscope.params import RunParams

# the command line and the output line of the C loop the harness expects
LOOP = r"""
#include <stdio.h>
#include <stdlib.h>
int main(int argc, char **argv) {
  int steps = atoi(argv[1]), n = atoi(argv[2]), w = atoi(argv[3]);
  volatile double x = 0;
  for (long i = 0; i < 20000000L; i++) x += 1e-9;
  printf("f64 rows=%d cols=%d steps=%d bead-updates/s=%.3g\n", n + 1, w + 1, steps,
         1.25e9 + x * 0);
  return 0;
}
"""
TINY = RunParams(L=8, W=16, a0=4, eps0=0.2)
needs_cc = pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                              reason="no C compiler on this machine: the anchor column is skipped")


def test_no_loop_no_anchor(tmp_path):
    with pytest.raises(AnchorUnavailable, match="no C loop given"):
        build_anchor(None)
    with pytest.raises(AnchorUnavailable, match="no C loop at"):
        build_anchor(tmp_path / "missing.c")


@needs_cc
def test_loop_built_run_and_read(tmp_path):
    src = tmp_path / "loop.c"
    src.write_text(LOOP)
    anchor = build_anchor(src)
    try:
        assert set(anchor.binaries) == {"float64", "float32"}
        wall, cpu = anchor.throughput("float32", 10, 8, 16, 1)
        assert wall == pytest.approx(1.25e9)
        work = 10 * 17 * 9  # steps x beads; the busy loop takes well over a millisecond
        assert 0 < cpu < work / 1e-3
    finally:
        anchor.close()
    assert not anchor.folder.exists()
    src.write_text("this is not C")
    with pytest.raises(AnchorUnavailable, match="building the C loop failed"):
        build_anchor(src)


def test_table_without_anchor_has_every_mode():
    table = anchor_table(None, lattices=(TINY,), repeat=1, work=2e4)
    assert [r["dtype"] for r in table["rows"]] == ["float64", "float32"]
    for row in table["rows"]:
        assert "C" not in row and row["lattice"] == [TINY.columns, TINY.n + 1]
        assert all(row[m]["wall"] > 0 and row[m]["cpu"] > 0 for m in MODES)
    text = table_report(table, "no C loop given")
    assert "no C column" in text and text.count("   17 x 9 ") == 4


@needs_cc
def test_table_ratios_are_taken_round_by_round(tmp_path):
    (tmp_path / "loop.c").write_text(LOOP)
    anchor = build_anchor(tmp_path / "loop.c")
    try:
        table = anchor_table(anchor, lattices=(TINY,), repeat=3, work=2e4)
    finally:
        anchor.close()
    for row in table["rows"]:
        assert row["C"]["wall"] == pytest.approx(1.25e9)
        for m in MODES:
            runs, c_runs = row[m]["runs"], row["C"]["runs"]
            assert len(runs) == len(c_runs) == 3
            for clock in ("wall", "cpu"):
                ratios = sorted(r[clock] / c[clock] for r, c in zip(runs, c_runs))
                assert row[m]["ratio"][clock] == pytest.approx(
                    {"median": ratios[1], "min": ratios[0], "max": ratios[2]})
                assert row[m][clock] == pytest.approx(sorted(r[clock] for r in runs)[1])
    text = table_report(table)
    assert text.count("x [") == 8 and "median of 3 interleaved rounds" in text
