"""Parameter validation and the command line's contract: JSON out, exit 2 on bad input."""

import json
import subprocess
import sys

import pytest
from pydantic import ValidationError

from crackscope.cli import main
from crackscope.params import RunParams


def test_paper_defaults_and_derived_units():
    p = RunParams(eps0=0.2)
    assert (p.E, p.eta, p.eps_c, p.d, p.L, p.W, p.a0) == (100, 80, 0.35, 1, 200, 1600, 400)
    assert p.k == 100 and p.tau == 0.8 and p.V0 == 1.25
    assert p.G == pytest.approx(0.5 * 100 * 0.04 * 200)
    assert p.G_over_G0 == pytest.approx((0.2 / 0.35) ** 2)
    assert p.crack_row == 99 and RunParams(L=21).crack_row == 10


@pytest.mark.parametrize("changes,field", [
    ({"E": -1}, "E"), ({"L": 3}, "L/d"), ({"W": 100.5}, "W/d"), ({"a0": 1600}, "a0"),
    ({"a0": 12.5}, "a0/d"), ({"d": 0.01}, "beads"),
])
def test_bad_parameters_name_the_field(changes, field):
    with pytest.raises(ValidationError) as info:
        RunParams(**changes)
    assert field in str(info.value)


def test_params_are_immutable():
    with pytest.raises(ValidationError):
        RunParams().E = 3


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "crackscope.cli", *args],
                          capture_output=True, text=True, timeout=300)


def test_cli_run_json(tmp_path):
    hist = tmp_path / "hist.csv"
    r = run_cli("run", "--eps0", "0.25", "--L", "20", "--W", "120", "--a0", "30",
                "--full-strip", "--json", "--history", str(hist))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for key in ("V", "V_err", "G", "G0", "V0", "G_over_G0", "V_over_V0", "stop_reason", "steps",
                "breaks_stretch", "breaks_shear", "sim_time", "wall_s"):
        assert key in out
    assert out["stop_reason"] in ("completed", "steady") and out["V"] > 0
    lines = hist.read_text().splitlines()
    assert lines[0] == "t,x_tip" and len(lines) > 20
    assert float(lines[-1].split(",")[1]) == out["x_final"]


@pytest.mark.parametrize("args,needle", [
    (["run", "--eps0", "0.2", "--L", "3"], "L/d must be at least 4"),
    (["run", "--eps0", "-0.1"], "eps0"),
    (["run", "--eps0", "abc"], "--eps0"),
    (["run", "--accuracy", "perfect"], "accuracy"),
    (["run", "--dt-frac", "2"], "--dt-frac"),
    (["frobnicate"], "unknown command"),
])
def test_cli_bad_input_exits_2_with_one_line(args, needle, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and "\n" not in err and "Traceback" not in err


def test_cli_instant():
    r = run_cli("run", "--eps0", "0.35", "--json")
    out = json.loads(r.stdout)
    assert r.returncode == 0 and out["stop_reason"] == "instant" and out["V"] == "inf"
