"""The package's public face: a light ``import crackscope``, its API's names, results that
convert to records and CSV, ``crackscope --version``, and commands whose extra is missing
(exit 2, one line naming the extra).  The API's examples run as doctests (docs/python.md)."""

from __future__ import annotations

import csv
import importlib.metadata
import io
import subprocess
import sys
from pathlib import Path

import pytest

import crackscope
from crackscope.batch import Results

BACKEND = Path(__file__).resolve().parents[1] / "backend"

#: a finder that refuses the named top-level modules, as if their extra were not installed
WITHOUT = """
import sys
class Missing:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {blocked!r}:
            raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
sys.meta_path.insert(0, Missing())
import importlib.util
_find = importlib.util.find_spec
importlib.util.find_spec = lambda name, *a: None if name.split('.')[0] in {blocked!r} else _find(name, *a)
from crackscope.cli import main
sys.exit(main({argv!r}))
"""


def cli_without(blocked: set[str], argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", WITHOUT.format(blocked=blocked, argv=argv)],
                          capture_output=True, text=True, cwd=cwd, timeout=120,
                          env={"PYTHONPATH": str(BACKEND), "PATH": "/usr/bin:/bin"})


def test_import_crackscope_is_light():
    code = ("import sys, crackscope; "
            "print(sorted(m for m in ('numpy', 'numba', 'pydantic', 'fastapi') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={"PYTHONPATH": str(BACKEND)}, timeout=60, check=True).stdout
    assert out.strip() == "[]"


def test_the_api_names_resolve_to_what_they_say():
    from crackscope import run, static, steady
    from crackscope.params import RunParams

    assert crackscope.RunParams is RunParams and crackscope.run_point is run.run_point
    assert crackscope.steady is steady and crackscope.static_tip_stress is static.static_tip_stress
    assert steady.point is steady.steady_point and steady.curve is steady.steady_curve
    assert set(crackscope.__all__) <= set(dir(crackscope))
    with pytest.raises(AttributeError, match="no attribute 'nonesuch'"):
        crackscope.nonesuch  # noqa: B018


def test_results_flatten_params_and_write_csv_through_a_temporary_file(tmp_path):
    rows = Results([{"params": {"eps0": 0.2, "L": 20.0}, "V": float("nan"), "V_dt": (1.0, 2.0)},
                    {"params": {"eps0": 0.3, "L": 20.0}, "V": float("inf"), "error": "timeout"}])
    assert rows.records()[0] == {"eps0": 0.2, "L": 20.0, "V": None, "V_dt": [1.0, 2.0]}
    assert rows.column("V") == [None, "inf"] and rows.columns()[-1] == "error"
    path = tmp_path / "curve.csv"
    text = rows.to_csv(path)
    assert path.read_text() == text and not list(tmp_path.glob("*.part"))
    back = list(csv.DictReader(io.StringIO(text)))
    assert back[0]["V_dt"] == "[1.0, 2.0]" and back[1]["error"] == "timeout" and back[1]["V"] == "inf"


def test_a_sweep_refuses_an_unknown_parameter():
    with pytest.raises(ValueError, match="epsilon: not a parameter; choose from E, eta"):
        crackscope.sweep(crackscope.RunParams(L=20, W=120, a0=30), "epsilon", [0.1])


def test_version_is_the_package_metadata():
    out = subprocess.run([sys.executable, "-m", "crackscope.cli", "--version"], capture_output=True,
                         text=True, env={"PYTHONPATH": str(BACKEND)}, timeout=60)
    assert out.returncode == 0
    assert out.stdout.strip() == f"crackscope {importlib.metadata.version('crackscope')}"


@pytest.mark.parametrize("blocked, argv, extra", [
    ({"matplotlib"}, ["reproduce", "--quick", "--out", "rep"], "reproduce"),
    ({"distributed"}, ["sweep", "--eps0", "0.1,0.2", "--dask", "tcp://127.0.0.1:9"], "dask"),
    ({"httpx"}, ["sweep", "--eps0", "0.1,0.2", "--server", "http://127.0.0.1:9"], "client"),
])
def test_a_missing_extra_is_one_line_naming_it(tmp_path, blocked, argv, extra):
    r = cli_without(blocked, argv, tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stderr.count("\n") == 1 and r.stdout == ""
    assert f"needs the '{extra}' extra" in r.stderr
    assert f"pip install 'crackscope[{extra}]'" in r.stderr
    assert list(tmp_path.iterdir()) == []  # refused before any work


def test_an_extra_met_past_the_checks_is_named_too(monkeypatch, capsys):
    """An extra's module imported deep inside a command's work (past ``check_extras``)
    ends in the same line; any other missing module stays a real error."""
    import crackscope.cli as cli
    import crackscope.cli.run as run_cmd

    def needs(name):
        def main(args):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return main

    monkeypatch.setattr(run_cmd, "main", needs("yaml"))
    assert cli.main(["run"]) == 2
    assert capsys.readouterr().err == ("crackscope run: error: needs the 'reproduce' extra "
                                       "(yaml is not installed): pip install 'crackscope[reproduce]'\n")
    monkeypatch.setattr(run_cmd, "main", needs("nonesuch"))
    with pytest.raises(ModuleNotFoundError):
        cli.main(["run"])


@pytest.mark.parametrize("argv, hint", [
    (["rnu"], "did you mean 'run'?"),
    (["run", "--epso", "0.2"], "did you mean --eps0?"),
    (["steady", "--G-over-g0=0.5"], "did you mean --G-over-G0?"),
    (["run", "--a0", "2000"], "error: --a0: a0 must be smaller than W"),
    (["run", "--L", "3"], "error: --L: L/d must be at least 4"),
    (["static", "--L", "5000", "--W", "5000"], "error: --L/--W: lattice of"),
])
def test_a_mistyped_command_or_flag_gets_a_suggestion(argv, hint, capsys):
    """(and a rule over several parameters names the flags it is about)"""
    from crackscope.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and hint in err


def test_durations_read_as_a_person_would_say_them():
    from crackscope.cli.toolkit import duration

    assert [duration(s) for s in (4, 30, 300, 5400, 9000)] == ["4 s", "30 s", "5 min", "1.5 h", "2.5 h"]


CORE_ONLY = """
import importlib, pkgutil, sys
class Missing:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {'distributed', 'dask', 'matplotlib', 'yaml', 'httpx', 'httpx2'}:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
sys.meta_path.insert(0, Missing())
import crackscope
names = [m.name for m in pkgutil.walk_packages(crackscope.__path__, 'crackscope.')
         if not m.name.endswith('__main__')]
for name in names:
    importlib.import_module(name)
from crackscope.api.app import create_app
from crackscope.settings import Settings
create_app(Settings(warmup=False, db_path=sys.argv[1]))
print(len(names))
"""


def test_the_core_imports_and_serves_without_any_extra(tmp_path):
    """Every module imports, and the app is built, with the extras' modules missing: they are
    imported only where a command needs them."""
    r = subprocess.run([sys.executable, "-c", CORE_ONLY, str(tmp_path / "store.db")],
                       capture_output=True, text=True, timeout=300,
                       env={"PYTHONPATH": str(BACKEND), "PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, r.stderr[-2000:]
    assert int(r.stdout.split()[-1]) > 50
