"""Messages of a live session: the controls it takes and the events it sends.

Text messages are JSON objects tagged by ``type``; binary frames follow the
layout of ``observers/frames.py``.  The web layer (``api/schemas.py``) adds
the connection's own messages (``hello``, ``busy``) and serves them all on
``/ws/live``.
"""

from __future__ import annotations

import json
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

from ..accuracy import AccuracyName
from ..observers.frames import Viewport
from ..validation import error_line

PROTOCOL_VERSION = 1

class Msg(BaseModel):
    model_config = ConfigDict(extra="forbid")


# -- client -> session ----------------------------------------------------------
class Start(Msg):
    type: Literal["start"]
    params: dict[str, Any] | None = Field(None, description="RunParams fields")
    scene: str | None = Field(None, description="a named scene instead of params")
    preset: str | None = Field(None, description="the stored preset these params are (a label, "
                               "echoed as started's scene); refused unless they are its own")
    accuracy: AccuracyName | None = None
    paused: bool = False
    viewport: Viewport | None = None


class SetEps0(Msg):
    type: Literal["set_eps0"]
    eps0: float = Field(gt=0)


class Pause(Msg):
    type: Literal["pause"]


class Resume(Msg):
    type: Literal["resume"]


class Step(Msg):
    type: Literal["step"]
    breaks: int = Field(1, ge=1, le=10_000, description="advance until the tip moved this far")


class Reset(Msg):
    type: Literal["reset"]


class Speed(Msg):
    type: Literal["speed"]
    factor: float = Field(gt=0, le=1, description="fraction of full speed")


class SetView(Viewport):
    type: Literal["view"]


class Ping(Msg):
    type: Literal["ping"]
    id: int | str | None = None


CLIENT_CLASSES = (Start, SetEps0, Pause, Resume, Step, Reset, Speed, SetView, Ping)
ClientMessage = Annotated[Union[CLIENT_CLASSES], Field(discriminator="type")]
CLIENT_MESSAGE = TypeAdapter(ClientMessage)
CLIENT_TYPES = tuple(c.model_fields["type"].annotation.__args__[0] for c in CLIENT_CLASSES)


# -- session -> client ----------------------------------------------------------
class Error(Msg):
    type: Literal["error"] = "error"
    message: str
    detail: Any = None


class Started(Msg):
    type: Literal["started"] = "started"
    params: dict[str, float]
    accuracy: str
    scene: str | None
    derived: dict[str, float]


class Ack(Msg):
    type: Literal["ack"] = "ack"
    of: str
    state: str


class Stats(Msg):
    """Latest state (replaced, not queued): tip, current V estimate, G/G0."""

    type: Literal["stats"] = "stats"
    t: float
    x_tip: float
    V: float | None
    V_err: float | None
    V_over_V0: float | None
    G_over_G0: float
    eps0: float
    breaks_stretch: int
    breaks_shear: int
    steady: bool
    state: str
    segment: int
    fps: float
    steps_per_s: float


class Breaks(Msg):
    """Bond breaks since the last batch: rows [t, kind (0 stretch, 1 shear), column, row, tip]."""

    type: Literal["breaks"] = "breaks"
    items: list[list[float]]


class Ligament(Msg):
    """The tip passed intact crack-layer bonds: a ligament left behind it (since the
    last such message).  ``bonds``: the columns passed, from ``x_from`` up to the
    break at ``x_to``; the ligament may break later, or stay."""

    type: Literal["ligament"] = "ligament"
    t: float
    jumps: int
    bonds: int
    x_from: float
    x_to: float
    message: str


class Point(Msg):
    """A steady (V, G) point of this session, one per eps0 segment (upserted by segment)."""

    type: Literal["point"] = "point"
    segment: int
    eps0: float
    G_over_G0: float
    V: float
    V_err: float
    V_over_V0: float
    arrested: bool = False
    final: bool = False
    params: dict[str, float]
    sites_per_step: float | None = None  # V dt/d: the tip advance per step
    step_limited: bool = False            # the step may set V beyond the preset's bound


class Profile(Msg):
    """Crack-layer opening near the tip in units of eps_c*d, just before and after a break.

    ``x`` is the column relative to the tip bond (negative behind the tip)."""

    type: Literal["profile"] = "profile"
    t: float
    x: list[float]
    before: list[float]
    after: list[float]
    G_over_G0: float
    V_over_V0: float | None


class Stopped(Msg):
    """The run stopped at simulated time ``t`` (the stats and the frame sent with it show
    the same ``t``); ``idle``: how long the tip had not moved, where the rule was that."""

    type: Literal["stopped"] = "stopped"
    reason: Literal["arrested", "shattered", "non_finite", "instant"]
    message: str
    t: float
    idle: float | None = None


def as_page_writes(x: float, digits: int = 5) -> str:
    """``x`` as the page's read-outs write it (JavaScript's ``x.toPrecision(digits)``), so
    that a message and the read-out beside it say the same number the same way."""
    mantissa, exp = f"{x:.{digits - 1}e}".split("e")
    e = int(exp)
    if -7 < e < digits:
        return f"{x:.{digits - 1 - e}f}"
    return f"{mantissa}e{e:+d}"


def describe_error(exc: Exception) -> tuple[str, Any]:
    """A short message and a JSON-able detail for a rejected client message."""
    if isinstance(exc, ValidationError):
        errs = exc.errors(include_url=False, include_context=False, include_input=False)
        return "invalid message: " + error_line(exc), _jsonable(errs)
    return str(exc), None


def _jsonable(detail):
    try:
        json.dumps(detail)
        return detail
    except (TypeError, ValueError):
        return str(detail)
