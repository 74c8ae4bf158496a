"""The one flattener of pydantic validation errors into "field: rule" lines.

A model-level rule that names its field itself ("eta: makes tau = ...") keeps that name,
so every line starts with the field it is about; ``rename`` maps a field to what the
caller calls it (a command-line flag, a JSON path).
"""

from __future__ import annotations

from typing import Callable

from pydantic import ValidationError


def error_lines(exc: ValidationError, rename: Callable[[str], str] | None = None,
                fields=()) -> list[str]:
    """One "field: rule" line per error.  ``fields``: names a model-level message may
    start with (then renamed too)."""
    rename = rename or (lambda name: name)
    lines = []
    for err in exc.errors():
        loc = [str(x) for x in err.get("loc", ())]
        msg = err["msg"].removeprefix("Value error, ").splitlines()[0]
        if loc:
            lines.append(f"{rename('.'.join(loc))}: {msg}")
            continue
        head, sep, rest = msg.partition(": ")
        lines.append(f"{rename(head)}: {rest}" if sep and head in fields else msg)
    return lines


def error_line(exc: ValidationError, rename: Callable[[str], str] | None = None,
               fields=()) -> str:
    """All errors of ``exc`` on one line."""
    return "; ".join(error_lines(exc, rename, fields))
