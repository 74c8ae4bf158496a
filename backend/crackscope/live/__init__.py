"""The live explorer's engine side: one running lattice per client.

``session.py`` (the thread and its loop), ``controls.py`` (``ControlHandler``: a table
from control message to handler), ``work.py`` (``LiveRun``: the lattice, its chunks under
the engine's trackers, its stops), ``output.py`` (``LiveOutput``: frames, stats, tip
profiles), ``segment.py`` (one eps0 held: its tip path, fit and V–G point),
``outbox.py`` (bounded messages to the client), ``messages.py`` (the protocol).
The web layer (``api/routes/live.py``) owns the socket and the slots.
"""

from .outbox import Outbox
from .session import LiveSession, warm_up

__all__ = ["LiveSession", "Outbox", "warm_up"]
