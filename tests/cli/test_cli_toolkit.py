"""The toolkit's promises: --help describes every option and lists every choice, the
parameter flags come from RunParams, progress bars only on a terminal, and one JSON rule
for non-finite numbers.  (An interrupted ``accuracy``: tests/test_accuracy_table.py.)"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from crackscope import jsonsafe
from crackscope.accuracy import PRESETS
from crackscope.cli import COMMANDS, command, main
from crackscope.cli.toolkit import Bar, param_flag, progress_on
from crackscope.params import RunParams

BACKEND = Path(__file__).resolve().parents[2] / "backend"


def _options(ap: argparse.ArgumentParser):
    return [a for a in ap._actions if a.option_strings and a.help != argparse.SUPPRESS]


@pytest.mark.parametrize("name", COMMANDS)
def test_help_describes_every_option_and_lists_every_choice(name, capsys):
    ap = command(name).parser(name)
    for action in _options(ap):
        assert action.help and len(action.help) > 8, (name, action.option_strings)
    assert main([name, "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    for action in _options(ap):
        for opt in action.option_strings:
            assert opt in text, (name, opt)
        for choice in action.choices or ():
            assert str(choice) in text, (name, choice)
    accuracy = [a for a in _options(ap) if "--accuracy" in a.option_strings]
    for a in accuracy:
        assert list(a.choices) == list(PRESETS)


def test_parameter_flags_come_from_runparams(capsys):
    assert main(["run", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    for name, field in RunParams.model_fields.items():
        assert f"{param_flag(name)} {name.upper()} {field.description} " \
               f"(paper: {field.default:g})" in text


def test_progress_only_on_a_terminal(capsys, monkeypatch):
    off, on = argparse.Namespace(progress=None), argparse.Namespace(progress=True)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False)
    assert progress_on(off) is False and progress_on(on) is True
    assert progress_on(argparse.Namespace(progress=False)) is False
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert progress_on(off) is True
    for enabled in (False, True):
        bar = Bar("x", enabled=enabled, delay=0.0)
        bar(0.5)
        bar.close()
        err = capsys.readouterr().err
        assert ("\r" in err) is enabled


def _cli(*args, cwd, **kw):
    env = {**os.environ, "PYTHONPATH": str(BACKEND)}
    return subprocess.Popen([sys.executable, "-m", "crackscope.cli", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kw)


def _communicate(p) -> tuple[str, str]:
    """stdout and stderr as text, with "\r" kept as it is."""
    out, err = p.communicate(timeout=280)
    return out.decode(), err.decode()


@pytest.mark.timeout(300)
def test_run_writes_no_progress_into_a_log(tmp_path):
    """The same run (long enough for a bar) with stderr into a file: a bar only on --progress."""
    args = ["run", "--L", "60", "--W", "1200", "--a0", "90", "--eps0", "0.16", "--full-strip",
            "--accuracy", "precise", "--until-steady", "0.0001", "--start", "homogeneous"]
    plain, forced = _cli(*args, cwd=tmp_path), _cli(*args, "--progress", cwd=tmp_path)
    (out, err), (out_forced, err_forced) = _communicate(plain), _communicate(forced)
    assert plain.returncode == 0 and forced.returncode == 0, err + err_forced
    assert "\r" in err_forced and "%" in err_forced
    assert err == "" and "stop reason" in out


def test_one_json_rule_for_non_finite_numbers():
    doc = {"V": math.inf, "neg": -math.inf, "nan": math.nan, "x": 1.5, "n": np.int64(3),
           "f32": np.float32(math.inf), "nested": [(math.nan, 2.0)], "ok": True}
    text = jsonsafe.dumps(doc)
    assert json.loads(text) == {"V": "inf", "neg": "-inf", "nan": None, "x": 1.5, "n": 3,
                                "f32": "inf", "nested": [[None, 2.0]], "ok": True}
    assert "NaN" not in text and "Infinity" not in text
    back = {k: jsonsafe.number(v) for k, v in json.loads(text).items() if k in ("V", "neg", "x")}
    assert back == {"V": math.inf, "neg": -math.inf, "x": 1.5}
    assert math.isnan(jsonsafe.number(None))
