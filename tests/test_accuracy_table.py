"""crackscope accuracy: the default ladder against the steady solver, and an
interrupted ladder that keeps the rows it finished."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from crackscope.accuracy import PRESETS
from crackscope.accuracy_table import LADDERS, settings
from crackscope.cli import main
from crackscope.run import STOP_REASONS
from jobhelpers import as_in_a_terminal


def test_default_ladder_states_its_cost_and_meets_the_bounds(tmp_path, capsys):
    assert main(["accuracy", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err.splitlines()
    ladder = LADDERS["quick"]
    n = len(ladder.points()) * len(settings(ladder))
    assert f"{n} runs" in err[0] and "expected about" in err[0]
    doc = json.loads((tmp_path / "accuracy.json").read_text())
    assert doc["complete"] and len(doc["rows"]) == n
    for row in doc["rows"]:
        assert row["stop_reason"] in STOP_REASONS
        if row["setting"] in PRESETS:
            assert abs(row["rel_error"]) <= PRESETS[row["setting"]].V_bound, row
            assert not row["step_limited"]
    top = [r for r in doc["rows"] if r["eps0_over_epsc"] == max(ladder.ratios)]
    fixed = [r for r in top if r["setting"].startswith("fixed")]
    assert fixed and all(r["step_limited"] for r in fixed)  # V = d/dt, and said so


def test_an_interrupted_ladder_keeps_its_finished_rows(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "backend")}
    proc = subprocess.Popen([sys.executable, "-m", "crackscope.cli", "accuracy", "--ladder",
                             "long", "--out", str(tmp_path)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=as_in_a_terminal)
    rows_file = tmp_path / "accuracy.csv"
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and proc.poll() is None:
        if rows_file.exists() and len(rows_file.read_text().splitlines()) >= 2:
            break
        time.sleep(0.2)
    assert proc.poll() is None, "the long ladder ended before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "Traceback" not in err
    assert err.splitlines()[-1].startswith("crackscope accuracy: interrupted (")
    doc = json.loads((tmp_path / "accuracy.json").read_text())
    assert not doc["complete"] and len(doc["rows"]) >= 1
    with open(rows_file) as fh:  # the three files are written together
        assert len(list(csv.DictReader(fh))) == len(doc["rows"])
    assert f"({len(doc['rows'])} of " in err.splitlines()[-1]
    assert "partial" in (tmp_path / "accuracy.md").read_text()
    assert not list(tmp_path.glob("*.tmp"))
