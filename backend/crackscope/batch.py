"""Many points at once, for a notebook or a script: ``sweep`` and its ``Results``.

``sweep`` runs one parameter's values on the local process pool (the one the server and
``crackscope sweep`` use) or on a Dask cluster through a ``distributed.Client`` the caller
made; ``Results`` holds one row per point and converts to records (a list of flat dicts,
what ``pandas.DataFrame`` takes) and CSV.  Rows follow the one JSON rule
(``jsonsafe``): NaN is ``None``, an infinity is ``"inf"``.
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import dataclasses
import io
import json
import os
from pathlib import Path
from typing import Iterable, Sequence

from . import jsonsafe
from .params import RunParams


class Results(Sequence):
    """Rows of results, one per point: from ``RunResult`` / ``SteadyResult`` objects or
    dicts (a ``params`` dict is spread into its fields, so every row is flat)."""

    def __init__(self, rows: Iterable = ()):
        self._rows = [_flat(r) for r in rows]

    def __getitem__(self, i):
        return self._rows[i]

    def __len__(self) -> int:
        return len(self._rows)

    def __repr__(self) -> str:
        return f"Results({len(self)} rows)"

    def records(self) -> list[dict]:
        """The rows as a list of flat dicts (copies)."""
        return [dict(r) for r in self._rows]

    def columns(self) -> list[str]:
        seen: dict[str, None] = {}
        for r in self._rows:
            seen.update(dict.fromkeys(r))
        return list(seen)

    def column(self, name: str) -> list:
        """One field of every row (``jsonsafe.number`` reads a number's None/"inf" back)."""
        return [r.get(name) for r in self._rows]

    def to_csv(self, path: str | Path | None = None) -> str:
        """The rows as CSV (a header, then one line per point; lists as JSON); written
        to ``path`` when given (through a temporary file, renamed)."""
        buf = io.StringIO()
        w = csv.DictWriter(buf, self.columns(), lineterminator="\n")
        w.writeheader()
        for r in self._rows:
            w.writerow({k: json.dumps(v) if isinstance(v, list) else v for k, v in r.items()})
        text = buf.getvalue()
        if path is not None:
            path = Path(path)
            part = path.with_name(path.name + ".part")
            part.write_text(text, encoding="utf-8")
            part.replace(path)
        return text


def _flat(row) -> dict:
    if dataclasses.is_dataclass(row):
        row = row.to_dict() if hasattr(row, "to_dict") else dataclasses.asdict(row)
    row = jsonsafe.encode(dict(row))
    params = row.pop("params", None) or {}
    return {**params, **row}


def _never() -> bool:
    return False


def sweep(base: RunParams, name: str, values: Iterable[float], accuracy: str = "quick", *,
          workers: int | None = None, client=None, start: str | None = None) -> Results:
    """V at each value of one parameter of ``base`` (``name``: a ``RunParams`` field),
    in the order given: on ``workers`` local processes (default: one per core) or, with
    ``client`` (a ``distributed.Client``), as tasks on its cluster (its workers need
    crackscope installed).  A point that fails is a row with ``error``; Ctrl-C stops
    every running point."""
    if name not in RunParams.model_fields:
        raise ValueError(f"{name}: not a parameter; choose from {', '.join(RunParams.model_fields)}")
    points = [base.with_(**{name: float(v)}).model_dump() for v in values]
    if start is not None:
        points = [{**p, "start": start} for p in points]
    outcomes = _on_dask(client, points, accuracy) if client is not None \
        else _on_pool(workers, points, accuracy)
    return Results(_row(p, o) for p, o in zip(points, outcomes))


def _row(point: dict, outcome: dict) -> dict:
    if outcome.get("ok"):
        return outcome["result"]
    why = "cancelled" if outcome.get("cancelled") else outcome.get("error", "failed")
    return {"params": {k: v for k, v in point.items() if k != "start"}, "error": why}


def _on_dask(client, points: list[dict], accuracy: str) -> list[dict]:
    from .sweeps.executors import compute_point

    futures = [client.submit(compute_point, p, accuracy, _never, pure=False) for p in points]
    try:
        return client.gather(futures)
    except KeyboardInterrupt:
        client.cancel(futures)
        raise


def _on_pool(workers: int | None, points: list[dict], accuracy: str) -> list[dict]:
    """Each point on the local pool, at most ``capacity`` in flight (its cancel slots)."""
    from .sweeps.executors import LocalPoolExecutor

    pool = LocalPoolExecutor(workers or max(1, min(os.cpu_count() or 1, len(points))))
    outcomes: list[dict | None] = [None] * len(points)
    running: dict[cf.Future, tuple[int, object]] = {}
    todo = iter(enumerate(points))
    try:
        while True:
            for i, p in todo:
                task = pool.submit(p, accuracy)
                running[task.future] = (i, task)
                if len(running) >= pool.capacity:
                    break
            if not running:
                return outcomes
            done, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
            for fut in done:
                i, task = running.pop(fut)
                task.release()
                outcomes[i] = _outcome(fut)
    except KeyboardInterrupt:
        for _, task in running.values():
            task.cancel()
        raise
    finally:
        pool.close()


def _outcome(fut: cf.Future) -> dict:
    try:
        return fut.result()
    except Exception as exc:  # noqa: BLE001 - a worker that died: the point's row says so
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
