"""An outside yardstick for the kernel: a hand-written C/OpenMP loop doing the same
work per bead (the update and the threshold test of every bond, one-byte masks).

crackscope holds no C: the loop's source is named by ``crackscope bench --anchor PATH``
or ``CRACKSCOPE_ANCHOR_C``; it is built here with the system's C compiler and run as
a child process.  Its command line is ``binary [steps] [L/d] [W/d]`` and it prints
``bead-updates/s=<rate>``; the compile line is the one its header gives.
"""

from __future__ import annotations

import re
import resource
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

RATE = re.compile(r"bead-updates/s=([0-9.eE+-]+)")
FLAGS = ("-O3", "-march=native", "-fopenmp")


class AnchorUnavailable(Exception):
    """The C loop cannot be measured here (no source, no compiler, a failed build)."""


@dataclass(frozen=True)
class Anchor:
    """The C loop built once per dtype, in a folder removed with ``close``."""

    binaries: dict[str, Path]
    folder: Path

    def close(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)

    def throughput(self, dtype: str, steps: int, rows_n: int, columns_w: int,
                   threads: int) -> tuple[float, float]:
        """(bead-updates per wall second as the loop times itself, per CPU second of
        the whole child process) for ``steps`` steps of a lattice n × W/d."""
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        out = subprocess.run(["env", f"OMP_NUM_THREADS={threads}", str(self.binaries[dtype]),
                              str(steps), str(rows_n), str(columns_w)],
                             capture_output=True, text=True, timeout=600, check=False)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        match = RATE.search(out.stdout)
        if out.returncode != 0 or match is None:
            raise AnchorUnavailable(f"the C loop failed (exit {out.returncode}): "
                                    f"{(out.stderr or out.stdout).strip()[:200]}")
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        work = steps * (columns_w + 1) * (rows_n + 1)
        return float(match.group(1)), work / max(cpu, 1e-9)


def build_anchor(source: str | Path | None) -> Anchor:
    """Compile the C loop at ``source`` in float64 and float32, or raise
    AnchorUnavailable saying why."""
    if source is None:
        raise AnchorUnavailable("no C loop given (--anchor PATH or CRACKSCOPE_ANCHOR_C)")
    src = Path(source)
    if not src.is_file():
        raise AnchorUnavailable(f"no C loop at {src}")
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise AnchorUnavailable("no C compiler (cc, gcc) on this machine")
    folder = Path(tempfile.mkdtemp(prefix="crackscope-anchor-"))
    binaries = {}
    for dtype, define in (("float64", []), ("float32", ["-DREAL=float"])):
        out = folder / f"anchor_{dtype}"
        built = subprocess.run([cc, *FLAGS, *define, str(src), "-o", str(out)],
                               capture_output=True, text=True, timeout=120, check=False)
        if built.returncode != 0:
            shutil.rmtree(folder, ignore_errors=True)
            raise AnchorUnavailable(f"building the C loop failed: {built.stderr.strip()[:200]}")
        binaries[dtype] = out
    return Anchor(binaries, folder)
