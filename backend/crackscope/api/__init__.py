"""The web layer: FastAPI app, WebSocket live explorer, REST routes.

The engine is reached through ``crackscope.live``, the scene presets and the
jobs runner; nothing of the engine imports this package.  Importing it builds
nothing: ``create_app`` loads the app module when first asked for.
"""

__all__ = ["create_app"]


def __getattr__(name):
    if name == "create_app":
        from .app import create_app

        return create_app
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
