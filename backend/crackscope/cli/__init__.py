"""The ``crackscope`` command: one module per subcommand, all built from ``toolkit``.

Every subcommand module has ``parser()`` and ``main(args) -> exit status``; ``main``
checks every input and output path before it starts any work.  Bad input exits with
status 2 and one line on stderr, never a traceback.
"""

from __future__ import annotations

import difflib
import errno
import importlib
import importlib.util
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
    "jobs": "the sweep jobs of a store: list them, export one's results",
}
MODULE = {"run": "run", "static": "run"}  # the others live in a module of their name
#: a module only an extra installs -> that extra (pyproject.toml's optional-dependencies)
EXTRA_OF = {"distributed": "dask", "dask": "dask", "matplotlib": "reproduce",
            "yaml": "reproduce", "httpx": "client"}


def command(name: str):
    return importlib.import_module(f"{__name__}.{MODULE.get(name, name)}")


def usage() -> str:
    rows = "\n".join(f"  {name:<10} {text}" for name, text in COMMANDS.items())
    return (f"usage: crackscope COMMAND [options]   (crackscope COMMAND --help; "
            f"crackscope --version)\n\n{rows}")


def check_settings() -> None:
    """The CRACKSCOPE_* environment, read once: a bad variable is bad input too."""
    from pydantic import ValidationError

    from ..settings import get_settings
    from ..validation import error_line

    try:
        get_settings()
    except ValidationError as exc:
        raise UsageError(error_line(exc, lambda field: f"CRACKSCOPE_{field.upper()}")) from None


def missing_extra(module: str) -> str:
    extra = EXTRA_OF[module.split(".")[0]]
    return (f"needs the '{extra}' extra ({module.split('.')[0]} is not installed): "
            f"pip install 'crackscope[{extra}]'")


def check_extras(name: str, args) -> None:
    """The extras a command's work needs, before any work starts."""
    from ..settings import get_settings

    wanted = ["matplotlib"] if name == "reproduce" else []
    if getattr(args, "dask", None) or (name in ("serve", "sweep")
                                      and get_settings().dask_address
                                      and not getattr(args, "server", None)):
        wanted.append("distributed")
    if getattr(args, "server", None):
        wanted.append("httpx")
    for module in wanted:
        if importlib.util.find_spec(module) is None:
            raise UsageError(missing_extra(module))


def unknown_command(name: str) -> str:
    close = difflib.get_close_matches(name, COMMANDS, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return f"unknown command {name!r}{hint}; choose from {', '.join(COMMANDS)}"


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        print(f"crackscope: error: give a command: {', '.join(COMMANDS)}", file=sys.stderr)
        return 2
    if argv[0] in ("-h", "--help"):
        print(usage())
        return 0
    if argv[0] in ("-V", "--version"):
        from .. import __version__

        print(f"crackscope {__version__}")
        return 0
    name, rest = argv[0], argv[1:]
    try:
        if name not in COMMANDS:
            raise UsageError(unknown_command(name))
        mod = command(name)
        args = mod.parser(name).parse_args(rest)
        check_settings()
        check_extras(name, args)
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
    except ModuleNotFoundError as exc:  # an extra's module, met past check_extras
        if (exc.name or "").split(".")[0] not in EXTRA_OF:
            raise
        print(f"crackscope {name}: error: {missing_extra(exc.name)}", file=sys.stderr)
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
