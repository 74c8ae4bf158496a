"""The web layer: FastAPI app, WebSocket live explorer, health route.

Nothing here imports numba: the simulation is reached through ``crackscope.live``.
"""

from .app import create_app

__all__ = ["create_app"]
