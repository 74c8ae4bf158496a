"""The ``crackscope`` command: one module per subcommand, all built from ``toolkit``.

Every subcommand module has ``parser()`` and ``main(args) -> exit status``; ``main``
checks every input and output path before it starts any work.  Bad input exits with
status 2 and one line on stderr, never a traceback.
"""

from __future__ import annotations

import errno
import importlib
import sys

from .toolkit import UsageError

#: subcommand -> what it does (its module is crackscope.cli.<name>)
COMMANDS = {
    "run": "one crack-speed point (time stepping)",
    "static": "the static maximum tip stress and k2",
    "steady": "the travelling-wave (steady crack) solver",
    "sweep": "a V-G sweep over one parameter, as a job",
    "accuracy": "error in V against wall time for each accuracy setting",
    "bench": "kernel throughput and time to one V point",
    "reproduce": "the paper's figures and numbers beside ours",
    "serve": "the web explorer",
}
MODULE = {"run": "run", "static": "run"}  # the others live in a module of their name


def command(name: str):
    return importlib.import_module(f"{__name__}.{MODULE.get(name, name)}")


def usage() -> str:
    rows = "\n".join(f"  {name:<10} {text}" for name, text in COMMANDS.items())
    return f"usage: crackscope COMMAND [options]   (crackscope COMMAND --help)\n\n{rows}"


def check_settings() -> None:
    """The CRACKSCOPE_* environment, read once: a bad variable is bad input too."""
    from pydantic import ValidationError

    from ..settings import get_settings
    from ..validation import error_line

    try:
        get_settings()
    except ValidationError as exc:
        raise UsageError(error_line(exc, lambda field: f"CRACKSCOPE_{field.upper()}")) from None


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        print(f"crackscope: error: give a command: {', '.join(COMMANDS)}", file=sys.stderr)
        return 2
    if argv[0] in ("-h", "--help"):
        print(usage())
        return 0
    name, rest = argv[0], argv[1:]
    try:
        if name not in COMMANDS:
            raise UsageError(f"unknown command {name!r}; choose from {', '.join(COMMANDS)}")
        mod = command(name)
        args = mod.parser(name).parse_args(rest)
        check_settings()
        status = mod.main(args)
        sys.stdout.flush()  # a full disk or closed pipe under the output says so here
        return status
    except UsageError as exc:
        print(f"crackscope {name}: error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # a run the engine refuses before it allocates
        from ..footprint import RunRefused

        if not isinstance(exc, RunRefused):
            raise
        print(f"crackscope {name}: error: --{exc.field}: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        if exc.errno not in (errno.ENOSPC, errno.EPIPE, errno.EIO, errno.EFBIG, errno.EDQUOT):
            raise
        from .toolkit import output_failed

        print(f"crackscope {name}: error: {output_failed(exc)}", file=sys.stderr)
        return 2
    except SystemExit as exc:  # --help
        return exc.code if isinstance(exc.code, int) else 0
    except KeyboardInterrupt as exc:
        why = f" ({exc})" if str(exc) else ""
        print(f"crackscope {name}: interrupted{why}", file=sys.stderr)
        return 130
