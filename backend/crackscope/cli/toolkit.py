"""What every ``crackscope`` subcommand is built from.

One usage-error type, one parser (errors raise it, help shows defaults), the parameter
flags generated from ``RunParams`` (help text and paper defaults from its fields), number
types that refuse non-finite input, checks of output paths made before any work starts,
and one progress bar that only draws on a terminal.
"""

from __future__ import annotations

import argparse
import difflib
import math
import os
import signal
import sqlite3
import stat
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from ..params import RunParams
from ..validation import error_line

FIELDS = tuple(RunParams.model_fields)


class UsageError(Exception):
    """Bad input: reported as one line on stderr, exit status 2."""


class _Help(argparse.HelpFormatter):
    """Help lines end with the default, unless it is empty or the line gives it."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if (default not in (None, False, argparse.SUPPRESS) and "%(default)" not in text
                and "paper:" not in text and action.option_strings):
            text += " (default: %(default)s)"
        return text


class Parser(argparse.ArgumentParser):
    def __init__(self, command: str, description: str, **kwargs):
        super().__init__(prog=f"crackscope {command}", description=description,
                         formatter_class=_Help, allow_abbrev=False, **kwargs)

    def error(self, message):
        line = message.splitlines()[0].removeprefix("argument ")
        if line.startswith("unrecognized arguments: "):
            flag = line.removeprefix("unrecognized arguments: ").split()[0].split("=")[0]
            close = difflib.get_close_matches(flag, self._option_string_actions, n=1)
            line += f" (did you mean {close[0]}?)" if close else ""
        raise UsageError(line)


def say(line: str) -> None:
    """A line for the user on stderr (stdout holds the result)."""
    print(line, file=sys.stderr, flush=True)


# -- numbers ------------------------------------------------------------------------
class BadValue(argparse.ArgumentTypeError, ValueError):
    """A flag's value that is not what it must be (argparse shows the message)."""


def number(text: str) -> float:
    """A float (non-finite ones too: the model's validation names them)."""
    try:
        return float(text)
    except ValueError:
        raise BadValue(f"not a number: {text!r}") from None


def finite(text: str) -> float:
    v = number(text)
    if not math.isfinite(v):
        raise BadValue(f"must be a finite number, got {text!r}")
    return v


def count(text: str) -> int:
    """A whole number of at least 1."""
    try:
        v = int(text)
    except ValueError:
        raise BadValue(f"not a whole number: {text!r}") from None
    if v < 1:
        raise BadValue(f"must be at least 1, got {v}")
    return v


def in_range(value: float, lo: float, hi: float, flag: str, *, lo_open=True,
             hi_open=False) -> float:
    ok = (lo < value if lo_open else lo <= value) and (value < hi if hi_open else value <= hi)
    if not ok:
        raise UsageError(f"{flag}: must be in {'(' if lo_open else '['}{lo:g}, {hi:g}"
                         f"{')' if hi_open else ']'}, got {value:g}")
    return value


# -- parameter flags ----------------------------------------------------------------
def param_flag(field: str) -> str:
    return "--" + field.replace("_", "-")


def add_param_flags(ap: argparse.ArgumentParser, fields=FIELDS, *, type=number,
                    metavar=None, notes: dict | None = None) -> None:
    """One flag per RunParams field; help and paper default come from the field."""
    notes = notes or {}
    group = ap.add_argument_group("parameters (RunParams)")
    for name in fields:
        f = RunParams.model_fields[name]
        note = notes.get(name, f"paper: {f.default:g}")
        group.add_argument(param_flag(name), dest=name, type=type, default=None,
                           metavar=metavar or name.upper(), help=f"{f.description} ({note})")


def rename_field(name: str) -> str:
    return param_flag(name) if name in FIELDS else name


def params_from(args, fields=FIELDS, **extra) -> RunParams:
    """RunParams from the parsed flags; a validation error becomes one usage line."""
    from pydantic import ValidationError

    values = {f: getattr(args, f) for f in fields if getattr(args, f, None) is not None}
    try:
        from ..settings import get_settings

        return RunParams.limited(get_settings().max_beads, **{**values, **extra})
    except ValidationError as exc:
        line = error_line(exc, rename_field, FIELDS)
        flag = next((f for start, f in RULE_FLAGS.items() if line.startswith(start)), None)
        raise UsageError(f"{flag}: {line}" if flag else line) from None


#: RunParams' rules on several fields, by how their message starts -> the flags they name
RULE_FLAGS = {"a0 must": "--a0", "L/d must": "--L", "lattice of": "--L/--W"}


# -- output paths (checked before any work) ------------------------------------------
def _existing_ancestor(path: Path) -> Path:
    p = path.absolute()
    while not p.exists():
        p = p.parent
    return p


def check_out_file(path: str | None, flag: str) -> None:
    """A file we will write: its folder exists and is writable; it is no folder."""
    if path is None:
        return
    p = Path(path)
    if p.is_dir():
        raise UsageError(f"{flag}: {path} is a folder")
    if p.exists() and not p.is_file():
        mode = p.stat().st_mode
        if not (stat.S_ISCHR(mode) or stat.S_ISFIFO(mode)):
            raise UsageError(f"{flag}: {path} is neither a regular file nor a device or FIFO")
        return  # written through (write_atomic)
    folder = p.absolute().parent
    if not folder.is_dir():
        raise UsageError(f"{flag}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise UsageError(f"{flag}: {path} is not writable")


def check_out_dir(path: str | None, flag: str) -> None:
    """A folder we will create or write into."""
    if path is None:
        return
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise UsageError(f"{flag}: {path} exists and is not a folder")
    base = _existing_ancestor(p)
    if not base.is_dir():
        raise UsageError(f"{flag}: {base} is not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise UsageError(f"{flag}: {base} is not writable")


def check_store(path: str | None, flag: str) -> None:
    """An SQLite store: a new file in a writable folder, or an existing database."""
    if path is None:
        return
    p = Path(path)
    if not p.exists():
        check_out_dir(str(p.absolute().parent), flag)
        return
    if p.is_dir():
        raise UsageError(f"{flag}: {path} is a folder")
    if not p.is_file():
        raise UsageError(f"{flag}: {path} is not a regular file (an SQLite store is one, "
                         "with a journal beside it)")
    try:
        db = sqlite3.connect(f"file:{p.absolute()}?mode=ro", uri=True)
        try:
            db.execute("SELECT count(*) FROM sqlite_master").fetchone()
        finally:
            db.close()
    except sqlite3.Error as exc:
        raise UsageError(f"{flag}: {path} is not an SQLite store ({exc})") from None
    if not os.access(p, os.W_OK):
        raise UsageError(f"{flag}: {path} is not writable")


# -- progress -------------------------------------------------------------------------
def duration(seconds: float) -> str:
    """A rough duration for a person: "30 s", "5 min", "1.5 h"."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 5400 else f"{seconds / 3600:.1f} h"


def add_progress_flag(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                    help="draw a progress bar on stderr (default: only when stderr is a "
                         "terminal)")


def progress_on(args) -> bool:
    flag = getattr(args, "progress", None)
    return sys.stderr.isatty() if flag is None else flag


class Bar:
    """A one-line progress bar on stderr, drawn once the work has taken ``delay`` s."""

    def __init__(self, label: str, enabled: bool, delay: float = 1.5):
        self.label, self.enabled, self.delay = label, enabled, delay
        self.t0, self.last = time.monotonic(), ""

    def __call__(self, fraction: float, detail: str = "") -> None:
        if not self.enabled or (not self.last and time.monotonic() - self.t0 < self.delay):
            return
        n = int(30 * min(max(fraction, 0.0), 1.0))
        line = (f"\r{self.label} [{'#' * n}{'.' * (30 - n)}] {100 * fraction:5.1f}%"
                f"{'  ' + detail if detail else ''}  {time.monotonic() - self.t0:6.1f} s")
        if line != self.last:
            sys.stderr.write(line)
            sys.stderr.flush()
            self.last = line

    def close(self) -> None:
        if self.last:
            sys.stderr.write("\n")
            sys.stderr.flush()


@contextmanager
def uninterrupted():
    """Hold Ctrl-C (SIGINT) back until the block is done: files written together stay
    consistent; the interrupt arrives right after."""
    blocked = {signal.SIGINT}
    old = signal.pthread_sigmask(signal.SIG_BLOCK, blocked)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def write_atomic(path: str | Path, text: str) -> None:
    """Write through a temporary file beside ``path``: readers see old or new, never half.

    A symlink is followed (its target is replaced, the link stays); a terminal, a device
    or a FIFO is written through, as a shell's redirection would; anything else that is
    no regular file is refused.  A failed write is a one-line UsageError."""
    path = Path(path)
    target = Path(os.path.realpath(path))
    try:
        mode = target.stat().st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise UsageError(f"{path}: {exc.strerror}") from None
    try:
        if mode is not None and (stat.S_ISCHR(mode) or stat.S_ISFIFO(mode)):
            with open(target, "w") as f:
                f.write(text)
            return
        if mode is not None and not stat.S_ISREG(mode):
            raise UsageError(f"{path} is neither a regular file nor a device or FIFO")
        tmp = target.with_name(f".{target.name}.tmp")
        try:
            tmp.write_text(text)
            os.replace(tmp, target)
        finally:
            tmp.unlink(missing_ok=True)
    except OSError as exc:
        raise UsageError(f"cannot write {path}: {exc.strerror or exc}") from None


def output_failed(exc: OSError) -> str:
    """The line for a failed write of the standard output (a full disk, a closed pipe);
    what is still buffered then goes nowhere, so that leaving raises nothing more."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass
    return f"cannot write the output: {exc.strerror or exc}"
