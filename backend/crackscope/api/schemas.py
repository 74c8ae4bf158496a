"""The WebSocket protocol of ``/ws/live``: every message, in one place.

Text messages are JSON objects tagged by ``type``.  The client sends
``ClientMessage``s; the server answers with ``ServerMessage``s and streams
binary frames (see ``FRAME_HEADER``).

Binary frame layout (little endian)::

    header   FRAME_HEADER (struct format below, FRAME_HEADER_SIZE = 56 bytes)
    u        displacement u at (column x0 + c*sx, rows[r]), column-major:
             quant 0: float32[gx*gy];  quant 1: uint16[gx*gy], u = code * u_scale
             (u lies in [0, eps0*n*d] between the grips, so 16 bits resolve
             eps0*L/65535, far below eps_c*d)
    rows     uint16[gy]      lattice rows sampled (always includes m and m+1)
    stretch  uint8[gx*gy]    max stretch-bond strain of the cell (rows[r]..rows[r+1]),
                             0..250 = 0..1 of eps_c, 255 = a broken bond in the cell
    shear    uint8[gx*gy]    max |shear-bond strain| of the cell (columns c..c+1), same code

Columns are global (``x0``: global column of grid column 0; the live window
starts at ``win0`` and holds ``win_nc`` columns); ``tip`` is the global tip count
(``x_tip / d``).
"""

from __future__ import annotations

import struct
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter

PROTOCOL_VERSION = 1
FRAME_MAGIC = b"CSF1"
#: magic, seq, t, eps0, x0, tip, win0, win_nc, gx, gy, sx, sy, n, m, flags, quant, u_scale
FRAME_HEADER = struct.Struct("<4sIdfiiiiHHHHHHHHf")
QUANT_FLOAT32, QUANT_UINT16 = 0, 1
FRAME_HEADER_SIZE = FRAME_HEADER.size
FLAG_PAUSED, FLAG_ARRESTED, FLAG_RESET = 1, 2, 4
STRAIN_SCALE = 250  # code of a bond exactly at threshold
STRAIN_BROKEN = 255

Accuracy = Literal["preview", "standard", "precise"]


class _Msg(BaseModel):
    model_config = ConfigDict(extra="forbid")


# -- client -> server -------------------------------------------------------
class Viewport(_Msg):
    """What the client draws: the frame is downsampled to at most this."""

    width: int = Field(800, ge=8, le=8192, description="pixels across")
    height: int = Field(400, ge=8, le=8192, description="pixels down")
    mode: Literal["tip", "window"] = Field("tip", description="follow the tip or show the window")
    span: int = Field(240, ge=8, le=100_000, description="columns shown in the tip view")


class Start(_Msg):
    type: Literal["start"]
    params: dict[str, Any] | None = Field(None, description="RunParams fields")
    scene: str | None = Field(None, description="a named scene instead of params")
    accuracy: Accuracy | None = None
    paused: bool = False
    viewport: Viewport | None = None


class SetEps0(_Msg):
    type: Literal["set_eps0"]
    eps0: float = Field(gt=0)


class Pause(_Msg):
    type: Literal["pause"]


class Resume(_Msg):
    type: Literal["resume"]


class Step(_Msg):
    type: Literal["step"]
    breaks: int = Field(1, ge=1, le=10_000, description="advance until the tip moved this far")


class Reset(_Msg):
    type: Literal["reset"]


class Speed(_Msg):
    type: Literal["speed"]
    factor: float = Field(gt=0, le=1, description="fraction of full speed")


class SetView(Viewport):
    type: Literal["view"]


class Ping(_Msg):
    type: Literal["ping"]
    id: int | str | None = None


ClientMessage = Annotated[
    Union[Start, SetEps0, Pause, Resume, Step, Reset, Speed, SetView, Ping],
    Field(discriminator="type"),
]
CLIENT_MESSAGE = TypeAdapter(ClientMessage)
CLIENT_TYPES = ("start", "set_eps0", "pause", "resume", "step", "reset", "speed", "view", "ping")


# -- server -> client -------------------------------------------------------
class Hello(_Msg):
    type: Literal["hello"] = "hello"
    version: int = PROTOCOL_VERSION
    frame_rate: float
    scenes: dict[str, dict[str, Any]]
    accuracy: list[str]
    client_types: list[str] = list(CLIENT_TYPES)


class Busy(_Msg):
    type: Literal["busy"] = "busy"
    message: str
    max_live: int


class Error(_Msg):
    type: Literal["error"] = "error"
    message: str
    detail: Any = None


class Started(_Msg):
    type: Literal["started"] = "started"
    params: dict[str, float]
    accuracy: str
    scene: str | None
    derived: dict[str, float]


class Ack(_Msg):
    type: Literal["ack"] = "ack"
    of: str
    state: str


class Stats(_Msg):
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


class Breaks(_Msg):
    """Bond breaks since the last batch: rows [t, kind (0 stretch, 1 shear), column, row, tip]."""

    type: Literal["breaks"] = "breaks"
    items: list[list[float]]


class Point(_Msg):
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


class Profile(_Msg):
    """Crack-layer opening near the tip in units of eps_c*d, just before and after a break.

    ``x`` is the column relative to the tip bond (negative behind the tip)."""

    type: Literal["profile"] = "profile"
    t: float
    x: list[float]
    before: list[float]
    after: list[float]
    G_over_G0: float
    V_over_V0: float | None


class Stopped(_Msg):
    type: Literal["stopped"] = "stopped"
    reason: Literal["arrested", "non_finite", "instant"]
    message: str


ServerMessage = Annotated[
    Union[Hello, Busy, Error, Started, Ack, Stats, Breaks, Point, Profile, Stopped],
    Field(discriminator="type"),
]
SERVER_MESSAGE = TypeAdapter(ServerMessage)


def describe_error(exc: Exception) -> tuple[str, Any]:
    """A short message and a JSON-able detail for a rejected client message."""
    from pydantic import ValidationError

    if isinstance(exc, ValidationError):
        errs = exc.errors(include_url=False, include_context=False, include_input=False)
        parts = []
        for e in errs:
            loc = ".".join(str(x) for x in e["loc"]) or "message"
            parts.append(f"{loc}: {e['msg']}")
        return "invalid message: " + "; ".join(parts), errs
    return str(exc), None
