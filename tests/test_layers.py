"""Layers: every module imports on its own, and the engine never imports the web layer.

Each module is imported in a fresh child process, forked from one interpreter that
has loaded nothing of crackscope and no web framework (only numpy, numba, scipy
and pydantic, to keep the forks cheap): an import cycle inside crackscope, or an
engine module that pulls in the web layer, shows exactly as in a new interpreter.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "backend" / "crackscope"
WEB = ("fastapi", "starlette", "uvicorn")
#: the web layer and the modules allowed to reach it: the app, the CLI entry point
#: (``crackscope serve``) and the reproduction (it drives whole runs from the top)
NOT_ENGINE = ("crackscope.api", "crackscope.cli", "crackscope.reproduce")
#: the only modules that may load a web framework: the app and the command line (``serve``)
WEB_ALLOWED = ("crackscope.api", "crackscope.cli")

FORK_SERVER = r"""
import importlib, json, os, sys
import numpy, numba, scipy, scipy.sparse, pydantic  # noqa: F401 (cheap forks)
assert not [m for m in sys.modules if m.split('.')[0] in ('crackscope', 'fastapi', 'starlette', 'uvicorn')]
out = {}
for name in sys.argv[1:]:
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        try:
            importlib.import_module(name)
            res = {"ok": True, "loaded": sorted(m for m in sys.modules
                   if m.split('.')[0] in ('fastapi', 'starlette', 'uvicorn')
                   or m == 'crackscope.api' or m.startswith('crackscope.api.'))}
        except BaseException as exc:
            res = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
        os.write(w, json.dumps(res).encode())
        os._exit(0)
    os.close(w)
    with os.fdopen(r, 'rb') as f:
        data = f.read()
    os.waitpid(pid, 0)
    out[name] = json.loads(data) if data else {"ok": False, "error": "child died"}
print(json.dumps(out))
"""


def module_names() -> list[str]:
    names = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


@pytest.fixture(scope="module")
def imports() -> dict:
    env = {**os.environ, "PYTHONPATH": str(PACKAGE.parent)}
    proc = subprocess.run([sys.executable, "-c", FORK_SERVER, *module_names()], env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_package_has_its_modules():
    names = module_names()
    assert {"crackscope.kernels", "crackscope.live.session", "crackscope.api.app",
            "crackscope.observers.frames"} <= set(names)


def test_every_module_imports_in_a_fresh_interpreter(imports):
    failed = {name: r["error"] for name, r in imports.items() if not r["ok"]}
    assert not failed, failed
    assert set(imports) == set(module_names())


def test_no_engine_module_imports_the_web_layer(imports):
    engine = {n: r for n, r in imports.items()
              if not any(n == p or n.startswith(p + ".") for p in NOT_ENGINE)}
    assert "crackscope.live.session" in engine and "crackscope.sweeps.jobs" in engine
    leaks = {n: r["loaded"] for n, r in engine.items() if r.get("loaded")}
    assert not leaks, leaks


def test_only_the_web_layer_and_the_cli_load_a_web_framework(imports):
    outside = {n: [m for m in r["loaded"] if m.split(".")[0] in WEB]
               for n, r in imports.items()
               if not any(n == p or n.startswith(p + ".") for p in WEB_ALLOWED)}
    assert "crackscope.reproduce" in outside
    assert not {n: m for n, m in outside.items() if m}


def test_importing_the_web_package_builds_nothing(imports):
    assert imports["crackscope.api"]["loaded"] == ["crackscope.api"]


def test_only_settings_reads_the_environment():
    """CRACKSCOPE_* configuration goes through Settings; jit.py only sets the OpenMP
    runtime's spin count before numba loads it."""
    import ast

    allowed = {"settings.py", "jit.py"}
    readers = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Attribute) and node.attr in ("environ", "getenv")
                    and isinstance(node.value, ast.Name) and node.value.id == "os"):
                readers.append(f"{rel}:{node.lineno}")
    assert {r.split(":")[0] for r in readers} <= allowed, readers


# -- the static import graph and the engine's encapsulation ------------------------------
import ast  # noqa: E402

#: the engine: the kernels and the Simulation, its limits, step control, stop rules
#: (trackers) and the observers that read it between chunks
ENGINE = ("crackscope.kernels", "crackscope.jit", "crackscope.lattice", "crackscope.stepper",
          "crackscope.stepcontrol", "crackscope.starts", "crackscope.params",
          "crackscope.window", "crackscope.trackers", "crackscope.footprint",
          "crackscope.threads", "crackscope.steperror", "crackscope.observers",
          # it times the bare kernels on a Simulation's own arrays
          "crackscope.bench")
#: what only the Simulation itself may touch: its state (read-only ``state`` aside, for
#: the engine's readers), its private fields, and any assignment to one of its attributes
PRIVATE_STATE = ("state",)


def parsed_modules() -> dict[str, tuple[Path, ast.Module]]:
    return {name: (path, ast.parse(path.read_text()))
            for name, path in zip(module_names(), sorted(PACKAGE.rglob("*.py")))}


def imported(name: str, path: Path, tree: ast.Module, known) -> set[str]:
    """crackscope modules ``name`` imports, at its top or inside its functions."""
    pkg = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = pkg.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1] + ([base] if base else []))
            subs = {f"{base}.{a.name}" for a in node.names} & known
            out |= subs or {base}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return (out & known) - {name}


def test_no_import_circle_among_crackscope_modules():
    """Imports inside functions count too: a circle they dodge is still a circle."""
    mods = parsed_modules()
    graph = {n: imported(n, path, tree, set(mods)) for n, (path, tree) in mods.items()}
    assert "crackscope.kernels" in graph["crackscope.lattice"]  # the graph is read
    circles, done = [], set()

    def visit(n, path):
        if n in path:
            circles.append(path[path.index(n):] + [n])
            return
        if n in done:
            return
        for m in sorted(graph[n]):
            visit(m, path + [n])
        done.add(n)

    for n in sorted(graph):
        visit(n, [])
    assert not circles, circles


def sim_expression(node: ast.AST) -> bool:
    """``sim`` or ``<anything>.sim``: how the code outside the engine names a Simulation."""
    return (isinstance(node, ast.Name) and node.id == "sim") or (
        isinstance(node, ast.Attribute) and node.attr == "sim")


def test_no_module_outside_the_engine_touches_simulation_internals():
    outside, found = 0, []
    for name, (path, tree) in parsed_modules().items():
        if any(name == e or name.startswith(e + ".") for e in ENGINE):
            continue
        outside += 1
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and sim_expression(node.value) and (
                    node.attr in PRIVATE_STATE or node.attr.startswith("_")
                    or isinstance(node.ctx, ast.Store)):
                found.append(f"{name}:{node.lineno} .{node.attr}")
    assert outside > 40 and not found, found
