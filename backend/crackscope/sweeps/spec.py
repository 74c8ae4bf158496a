"""SweepSpec: base parameters, one swept parameter (a list or a range), an accuracy preset.

``SweepSpec.points()`` expands it into validated :class:`~crackscope.params.RunParams`.
Parsing checks each field; ``points()``/``check()`` then validate every point, so a
spec that passes is a spec that runs.  Errors name the field (``base.L``, ``values.3``,
``range.num`` ...), and nothing is written for a spec that fails.

Each point has an identity key, the SHA-256 of (parameters, accuracy, code version):
the store serves an identical point from its cache instead of recomputing it, and a
job's id is the hash of its ordered point keys and its owner (so the same client
submitting the same sweep twice is idempotent).
"""

from __future__ import annotations

import hashlib
import json
import math
from typing import Annotated, Literal

import numpy as np
from pydantic import (BaseModel, ConfigDict, Field, StringConstraints,
                      ValidationError, create_model, model_validator)

from .. import __version__
from ..accuracy import AccuracyName, StartName, get_accuracy
from ..footprint import RunRefused
from ..params import RunParams
from ..run import preflight
from ..settings import get_settings
from ..validation import error_line, error_lines

#: Parameters a sweep may vary (the RunParams fields).
SWEEPABLE = tuple(RunParams.model_fields)
SweepParam = Literal[SWEEPABLE]  # type: ignore[valid-type]

#: Hard ceiling on points in one spec (the server's own limit, CRACKSCOPE_MAX_POINTS_PER_JOB,
#: is usually lower).
HARD_MAX_POINTS = 1000
#: Largest magnitude accepted for any parameter (keeps ratios such as W/d finite).
MAX_VALUE = 1e6

Finite = Annotated[float, Field(allow_inf_nan=False, gt=0, le=MAX_VALUE)]


def _text(max_length: int):
    """A free text of at most ``max_length`` characters (pydantic refuses a lone surrogate)."""
    return Annotated[str, StringConstraints(max_length=max_length)]


def _base_fields() -> dict:
    out = {}
    for name, f in RunParams.model_fields.items():
        out[name] = (float, Field(f.default, gt=0, le=MAX_VALUE, allow_inf_nan=False,
                                  description=f.description))
    return out


#: RunParams' fields, finite and bounded, each optional with the paper's default.
BaseParams = create_model("BaseParams", __config__=ConfigDict(extra="forbid", frozen=True),
                          **_base_fields())


class SpecError(ValueError):
    """A spec that parsed but cannot run; ``loc`` names the field."""

    def __init__(self, loc: tuple, msg: str, value=None):
        super().__init__(msg)
        self.loc, self.msg, self.value = loc, msg, value

    def as_detail(self) -> dict:
        return {"type": "value_error", "loc": ["body", *self.loc], "msg": self.msg,
                "input": self.value}


def make_params(values: dict) -> RunParams:
    """RunParams from a dict; every failure (also overflow) becomes a one-line ValueError."""
    try:
        return RunParams.limited(get_settings().max_beads, **values)
    except ValidationError as exc:
        raise ValueError(error_line(exc)) from None
    except (ArithmeticError, ValueError, TypeError) as exc:
        raise ValueError(f"invalid parameters: {exc}") from None


class SweepRange(BaseModel):
    """``num`` values from ``start`` to ``stop`` inclusive, linear or log spacing."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    start: Finite
    stop: Finite
    num: int = Field(ge=1, le=HARD_MAX_POINTS)
    spacing: Literal["linear", "log"] = "linear"

    def values(self) -> list[float]:
        if self.num == 1:
            return [float(self.start)]
        if self.spacing == "log":
            v = np.geomspace(self.start, self.stop, self.num)
        else:
            v = np.linspace(self.start, self.stop, self.num)
        # 12 significant digits: 0.05 + 3 * step is 0.1 (not 0.10000000000000002), so the
        # identity key of a point does not depend on how its value was produced.
        return [float(f"{x:.12g}") for x in v]


def parse_range(text: str, log: bool = False) -> SweepRange:
    """``START:STOP:NUM`` (the CLI's form)."""
    parts = text.split(":")
    if len(parts) != 3:
        raise ValueError(f"a range is START:STOP:NUM, got {text!r}")
    try:
        start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise ValueError(f"a range is START:STOP:NUM with a whole NUM, got {text!r}") from None
    try:
        return SweepRange(start=start, stop=stop, num=num, spacing="log" if log else "linear")
    except ValidationError as exc:
        raise ValueError(error_lines(exc)[0]) from None


class SweepSpec(BaseModel):
    """A V–G sweep: ``param`` takes each of ``values`` (or the ``range``) on top of ``base``."""

    model_config = ConfigDict(extra="forbid", frozen=True, json_schema_extra={
        "examples": [{"base": {"L": 20, "W": 80, "a0": 20}, "param": "eps0",
                      "range": {"start": 0.1, "stop": 0.3, "num": 5}, "accuracy": "preview"}]})

    name: _text(200) | None = Field(None, description="free label, not part of the id")
    base: BaseParams = Field(default_factory=BaseParams)  # type: ignore[valid-type]
    param: SweepParam = Field("eps0", description="the swept parameter")  # type: ignore[valid-type]
    values: list[Finite] | None = Field(None, min_length=1, max_length=HARD_MAX_POINTS)
    range: SweepRange | None = None
    accuracy: AccuracyName = "standard"  # type: ignore[valid-type]
    start: StartName | None = Field(None, description=(
        "the initial state of every point (docs/accuracy.md, 'Starts'): 'homogeneous' is the "
        "paper's; default: the preset's ('steady')"))
    scene: _text(100) | None = Field(None, description=(
        "a named scene (crackscope.scene presets): its parameters are the base (fields given "
        "in 'base' override them) and its accuracy the default; the scene's effects must be "
        "the plain engine's"))

    @model_validator(mode="before")
    @classmethod
    def _scene_accuracy(cls, data):
        if isinstance(data, dict) and data.get("scene") and "accuracy" not in data:
            try:
                data = {**data, "accuracy": _scene(data["scene"]).accuracy}
            except (SpecError, TypeError):
                pass  # reported with its field by points()
        return data

    @model_validator(mode="after")
    def _one_source(self) -> "SweepSpec":
        if (self.values is None) == (self.range is None):
            raise ValueError("give exactly one of 'values' or 'range'")
        return self

    # -- expansion ---------------------------------------------------------
    def swept_values(self) -> list[float]:
        return list(self.values) if self.values is not None else self.range.values()

    def points(self, memory_budget: float | None = None) -> list[RunParams]:
        """Every point as RunParams; a SpecError (naming the field) if one cannot run
        (also if the engine would refuse it: see ``run.preflight``).

        The base is not validated on its own (sweeping ``a0`` over small values on a
        narrow strip is fine although the default ``a0`` would not fit): a failure is
        put on the swept values when some point runs or the message names the swept
        parameter, else on ``base``.
        """
        field = "values" if self.values is not None else "range"
        base = self.base.model_dump()
        if self.scene is not None:
            given = {k: base[k] for k in self.base.model_fields_set}
            base = {**_scene_params(self.scene), **given}
        out, errors = [], []
        for i, v in enumerate(self.swept_values()):
            try:
                p = make_params({**base, self.param: v})
                preflight(p, self.accuracy, memory_budget=memory_budget, start=self.start)
                out.append(p)
            except RunRefused as exc:  # a valid point this engine will not run
                errors.append((i, v, str(exc), exc.field))
            except ValueError as exc:
                errors.append((i, v, str(exc), None))
        if not errors and self.range is not None:
            past = [i for i, p in enumerate(out) if p.eps0 >= p.eps_c]
            if past:
                p = out[past[0]]
                end = "stop" if past[-1] == len(out) - 1 else "start"
                raise SpecError(("range", end), (
                    f"{self.param}={self.swept_values()[past[0]]:g} (point {past[0]}) puts eps0="
                    f"{p.eps0:g} at or past eps_c={p.eps_c:g}: G/G0 >= 1 has no steady crack (every "
                    "crack-layer bond breaks at once); end the range below eps_c (explicit "
                    "'values' may include such points: they stop as 'instant')"),
                    self.swept_values()[past[0]])
        if not errors:
            return out
        i, v, msg, culprit = errors[0]
        if culprit is not None and culprit != self.param:
            raise SpecError(("base", culprit), f"point {i} ({self.param}={v:g}): {msg}",
                            base.get(culprit))
        if out or self.param in msg or culprit == self.param:
            loc = ("values", i) if field == "values" else ("range",)
            raise SpecError(loc, f"{self.param}={v:g} (point {i}): {msg}", v)
        raise SpecError(("base",), msg, base)

    def point_start(self) -> str | None:
        """The start the points name: None where it is the preset's own (the same point)."""
        return None if self.start in (None, get_accuracy(self.accuracy).start) else self.start

    def check(self, max_points: int | None = None,
              memory_budget: float | None = None) -> list[RunParams]:
        """points(), also enforcing a server's points-per-job limit and memory budget."""
        vals = self.swept_values()
        if max_points is not None and len(vals) > max_points:
            loc = ("values",) if self.values is not None else ("range", "num")
            raise SpecError(loc, f"{len(vals)} points exceed this server's limit of "
                                 f"{max_points} per job (CRACKSCOPE_MAX_POINTS_PER_JOB)",
                            len(vals))
        return self.points(memory_budget)


def _scene(name: str):
    from ..scene import load_preset

    try:
        return load_preset(name)
    except ValueError as exc:
        raise SpecError(("scene",), str(exc), name) from None


def _scene_params(name: str) -> dict:
    """A preset scene's RunParams fields; refused if it needs effects a point cannot carry."""
    from ..scene import scene_to_run
    from ..stepper import Effects

    scene = _scene(name)
    params, effects, _ = scene_to_run(scene)
    plain = Effects(energy=effects.energy)
    if effects != plain or scene.dt_frac is not None:
        raise SpecError(("scene",), f"scene {name!r} switches on effects or a custom step "
                        "(inertia, disorder, crack-layer-only breaking, dt_frac); sweep "
                        "jobs run the plain engine at a named accuracy", name)
    return params.model_dump()


def point_params(p: RunParams, start: str | None = None) -> dict:
    """What a point stores and its worker runs: the parameters, and the start where it is
    not the preset's (``SweepSpec.point_start``)."""
    return {**p.model_dump(), **({"start": start} if start is not None else {})}


def point_key(p: RunParams, accuracy: str, version: str = __version__,
              start: str | None = None) -> str:
    """Identity of a point: SHA-256 of (parameters, the accuracy preset's name *and*
    definition, the start where it is not the preset's, code version): retuning a
    preset never serves stale points."""
    from dataclasses import asdict

    what = {"params": {k: float(v) for k, v in p.model_dump().items()},
            "accuracy": accuracy, "definition": asdict(get_accuracy(accuracy)),
            "version": version}
    if start is not None:
        what["start"] = start
    blob = json.dumps(what, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def job_id(keys: list[str], owner: str | None = None) -> str:
    """A job's id: the hash of its ordered point keys and its owner (so resubmission by
    the same owner is idempotent, and another owner's id cannot be derived from a spec)."""
    text = "\n".join(keys) if owner is None else "\n".join([*keys, "owner:" + owner])
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def spec_hash(spec: SweepSpec, owner: str | None = None, version: str = __version__) -> str:
    """The hash of (spec as submitted, owner, code version, accuracy definition): a spec
    submitted again is found by it without expanding its points."""
    from dataclasses import asdict

    what = {"spec": spec.model_dump(mode="json"), "owner": owner, "version": version,
            "definition": asdict(get_accuracy(spec.accuracy))}
    blob = json.dumps(what, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(blob.encode()).hexdigest()
