"""Bad input of every subcommand: exit status 2, exactly one line on stderr naming the
flag and the rule, nothing on stdout, no traceback, and no file written (no output, no
numba cache file: no work began).

The cases the command-line contract was broken by run through the real command, each in
its own process (``CASES``); the rest of the table runs through ``main`` in this process
(``MORE``), which is the same code without an interpreter start per case."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

BACKEND = Path(__file__).resolve().parents[2] / "backend"

# (argv, what the one stderr line must contain)
CASES = [
    (["bench", "--presets", "foo"], "--presets: unknown preset 'foo'"),
    (["accuracy", "--eps0", "x", "--out", "acc"], "unrecognized arguments: --eps0 x"),
    (["run", "--L", "inf"], "--L: Input should be a finite number"),
    (["run", "--a0", "inf"], "--a0: Input should be a finite number"),
    (["run", "--W", "1e400"], "--W: Input should be a finite number"),
    (["run", "--E", "inf"], "--E: Input should be a finite number"),
    (["run", "--eta", "1e308", "--accuracy", "preview"], "--eta: must be within 1e-30..1e+30"),
    (["run", "--E", "1e-320"], "--E: must be within 1e-30..1e+30"),
    (["run", "--eta", "1e29"], "--eta: makes relaxation_time"),
    (["run", "--history", "missing/h.csv"], "--history: folder"),
    (["static", "--L", "inf"], "--L: Input should be a finite number"),
    (["steady", "--V", "0.5", "--L", "inf"], "--L: Input should be a finite number"),
    (["steady", "--V", "0.5", "--L", "100000", "--method", "grid"], "L/d: the grid method at"),
    (["steady", "--G-over-G0", "2"], "--G-over-G0: must be in (0, 1)"),
    (["sweep", "--eps0", "0.1,0.2", "--out", "a-file"], "--out: a-file exists and is not a"),
    (["sweep", "--eps0", "0.1,0.2", "--db", "garbage.db"], "--db: garbage.db is not an SQLite"),
    (["serve", "--port", "BUSY"], "is in use"),
    (["frobnicate"], "unknown command 'frobnicate'"),
    ([], "give a command: run, static, steady, sweep, accuracy, bench, reproduce, serve"),
]

MORE = [
    (["accuracy", "--ladder", "huge"], "--ladder: invalid choice: 'huge'"),
    (["accuracy", "--out", "a-file"], "--out: a-file exists and is not a folder"),
    (["run", "--eps0", "nan"], "--eps0: Input should be a finite number"),
    (["run", "--eps0", "1e308"], "--eps0: must be within 1e-30..1e+30"),
    (["run", "--d", "1e-20"], "--d: makes relaxation_time"),
    (["run", "--E", "1e-29"], "--E: makes tau = eta/E"),
    (["run", "--eps0", "abc"], "--eps0: not a number: 'abc'"),
    (["run", "--E", "-1"], "--E: Input should be greater than 0"),
    (["run", "--L", "3"], "L/d must be at least 4"),
    (["run", "--accuracy", "perfect"], "--accuracy: invalid choice: 'perfect'"),
    (["run", "--dt-frac", "2"], "--dt-frac: must be in (0, 1]"),
    (["run", "--start", "warm"], "--start: invalid choice: 'warm'"),
    (["run", "--dt-frac", "nan"], "--dt-frac: must be a finite number"),
    (["run", "--until-steady", "1"], "--until-steady: must be in (0, 1)"),
    (["run", "--history", "a-folder"], "--history: a-folder is a folder"),
    (["run", "--bogus"], "unrecognized arguments: --bogus"),
    (["static", "--d", "1e-320"], "--d: must be within"),
    (["steady", "--G-over-G0", "1"], "--G-over-G0: must be in (0, 1)"),
    (["steady", "--V", "inf"], "--V: must be a finite number"),
    (["steady", "--V", "-1"], "--V: must be positive"),
    (["steady", "--M", "0", "--V", "1"], "--M: must be at least 1"),
    (["steady"], "give exactly one of --V, --G-over-G0, --curve and --limits"),
    (["steady", "--V", "1", "--curve"], "give exactly one of"),
    (["steady", "--V", "0.5", "--W", "800"], "--W/--a0: only with --limits"),
    (["steady", "--limits", "--L", "100000", "--W", "800000", "--a0", "200000"],
     "beads exceeds the limit"),
    (["steady", "--V", "0.5", "--E", "1e-320"], "--E: must be within 1e-30..1e+30"),
    (["steady", "--V", "0.5", "--L", "20.5"], "L/d: must be a whole number"),
    (["sweep", "--eps0", "0.1,0.2", "--db", "a-folder"], "--db: a-folder is a folder"),
    (["sweep", "--eps0", "0.1,inf"], "--eps0: Input should be a finite number"),
    (["sweep", "--eps0", "1e-320,0.2"], "(point 0): eps0: must be within 1e-30..1e+30"),
    (["sweep", "--eps0", "0.1,0.2", "--L", "inf"], "--L: Input should be a finite number"),
    (["sweep", "--eps0", "0.1,0.2", "--E", "1e308"], "--E: Input should be less than"),
    (["sweep", "--eps0", "0.1:0.3"], "--eps0: a range is START:STOP:NUM"),
    (["sweep", "--L", "20"], "sweep exactly one parameter"),
    (["sweep", "--eps0", "0.1,0.2", "--workers", "0"], "--workers: must be at least 1"),
    (["sweep", "--eps0", "0.1,0.2", "--accuracy", "fast"], "--accuracy: invalid choice"),
    (["reproduce", "--out", "a-file"], "--out: a-file exists and is not a folder"),
    (["reproduce", "--store", "garbage.db", "--out", "rep"], "--store: garbage.db is not an"),
    (["reproduce", "--workers", "0", "--out", "rep"], "--workers: must be at least 1"),
    (["reproduce", "--workers", "300", "--out", "rep"], "--workers: must be in 1..256"),
    (["bench", "--table", "--anchor", "missing.c"], "--anchor: no file missing.c"),
    (["bench", "--table", "--repeat", "0"], "--repeat: must be at least 1"),
    (["serve", "--port", "0"], "--port: must be at least 1"),
    (["serve", "--host", "no such host", "--port", "8000"], "--host: cannot resolve"),
]


def _files(root: Path) -> set[str]:
    """Every file and non-empty folder (numba makes its cache folder on import)."""
    return {str(p.relative_to(root)) for p in root.rglob("*")
            if p.is_file() or (p.is_dir() and any(p.iterdir()) and p.name != "numba-cache")}


def _prepare(case_dir: Path) -> set[str]:
    (case_dir / "a-file").write_text("x")
    (case_dir / "garbage.db").write_text("not a database\n")
    (case_dir / "a-folder").mkdir()
    return _files(case_dir)


def _run(case_dir: Path, argv: list[str]):
    before = _prepare(case_dir)
    env = {**os.environ, "PYTHONPATH": str(BACKEND),
           "NUMBA_CACHE_DIR": str(case_dir / "numba-cache"),
           "CRACKSCOPE_DB_PATH": str(case_dir / "default.db")}
    r = subprocess.run([sys.executable, "-m", "crackscope.cli", *argv], cwd=case_dir, env=env,
                       capture_output=True, text=True, timeout=120)
    return r, _files(case_dir) - before


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Every case run once, four at a time (each is an interpreter start, no work)."""
    busy = socket.socket()
    busy.bind(("127.0.0.1", 0))
    busy.listen()
    port = str(busy.getsockname()[1])
    try:
        jobs = {}
        with ThreadPoolExecutor(4) as pool:
            for i, (argv, _) in enumerate(CASES):
                argv = [port if a == "BUSY" else a for a in argv]
                jobs[i] = pool.submit(_run, tmp_path_factory.mktemp(f"case{i}"), argv)
            yield {i: f.result() for i, f in jobs.items()}
    finally:
        busy.close()


@pytest.mark.parametrize("i", range(len(CASES)), ids=[" ".join(c[0]) or "(none)" for c in CASES])
def test_bad_input_exits_2_with_one_line(results, i):
    argv, needle = CASES[i]
    r, new_files = results[i]
    check(argv, needle, r.returncode, r.stderr, r.stdout, new_files)


@pytest.mark.parametrize("argv,needle", MORE, ids=[" ".join(c[0]) for c in MORE])
def test_more_bad_input_exits_2_with_one_line(argv, needle, tmp_path, monkeypatch, capsys):
    from crackscope.cli import main

    before = _prepare(tmp_path)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("CRACKSCOPE_DB_PATH", str(tmp_path / "default.db"))
    rc = main(argv)
    out = capsys.readouterr()
    check(argv, needle, rc, out.err, out.out, _files(tmp_path) - before)


def check(argv, needle, rc, err, out, new_files):
    assert rc == 2, (rc, err[-2000:])
    assert err.count("\n") == 1 and err.endswith("\n"), err[-2000:]
    prefix = f"crackscope {argv[0]}: error: " if argv else "crackscope: error: "
    assert err.startswith(prefix), err
    assert needle in err, err
    assert "Traceback" not in err and "validation error for" not in err
    assert out == ""
    assert not new_files, new_files
