"""Settings of a crackscope process: one model, read from the environment (prefix ``CRACKSCOPE_``).

This is the only place that reads the environment.  The server reaches its
settings through the ``get_settings`` dependency (``api/settings.py``; tests
override it, or pass a ``Settings`` to ``create_app``); the command line and the
sweep workers call ``get_settings()``.  The engine never reads them: its limits
(beads, memory, thread picking, the steady solver's cost) are passed in.
"""

from __future__ import annotations

import json
import os
import typing
from functools import lru_cache
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from .params import DEFAULT_MAX_BEADS

#: The explorer's page, shipped inside the package (package data of the wheel).
FRONTEND_DIR = Path(__file__).resolve().parent / "frontend"

REPO_ROOT = Path(__file__).resolve().parents[2]


ENV_PREFIX = "CRACKSCOPE_"


class Settings(BaseModel):
    """Each field from ``CRACKSCOPE_<FIELD>`` (any case) unless given; list fields as JSON.

    (A plain model: pydantic-settings would cost a second of imports at every start.)"""

    model_config = ConfigDict(extra="ignore")

    host: str = "127.0.0.1"
    port: int = Field(8000, ge=0, le=65535)
    max_live: int = Field(default_factory=lambda: os.cpu_count() or 1, ge=0,
                          description="simultaneous live simulations")
    frame_rate: float = Field(60.0, gt=0, le=240, description=(
        "frames per second at most (a page that acknowledges its frames sets the rate below it)"))
    db_path: Path = Path(".crackscope/crackscope.db")
    dask_address: str | None = None
    frontend_dir: Path = Field(FRONTEND_DIR, description=(
        "the explorer's page (index.html, src/, styles.css); default: the installed package's"))
    warmup: bool = Field(True, description="compile the kernels in the lifespan")
    serve_while_warming: bool = Field(False, description=(
        "answer pages while the kernels compile (crackscope serve); otherwise the lifespan "
        "waits for them"))
    live_queue: int = Field(64, ge=4, description="must-arrive messages queued per client")
    max_shares: int = Field(16, ge=0, description="shared live sessions at once")
    max_viewers: int = Field(100, ge=1, description="viewers of one shared session")
    max_connections: int = Field(512, ge=8, description=(
        "open connections (HTTP and WebSocket) before new ones get 503 (docs/limits.md)"))
    live_waiting: int = Field(64, ge=0, description=(
        "clients kept in line for a live slot (beyond: told busy and closed)"))
    live_accuracy: str = Field("preview", description="accuracy preset of a live run "
                               "when the start message names none")
    max_points_per_job: int = Field(200, ge=1, description="points one sweep job may hold")
    max_queued_jobs: int = Field(32, ge=1, description="unfinished jobs before 429")
    workers: int | None = Field(None, ge=1, description="local pool processes (None: one per core)")
    point_timeout_s: float = Field(3600.0, gt=0, description="wall-time limit of one point")
    max_beads: int = Field(DEFAULT_MAX_BEADS, ge=1, description="largest lattice a run may ask for")
    steady_max_bytes: float | None = Field(None, gt=0, description=(
        "memory one steady point may use (None: steady.STEADY_MAX_BYTES, 2 GiB)"))
    steady_max_evaluations: float | None = Field(None, gt=0, description=(
        "kernel evaluations one exact steady point may cost, about 1.4 us each (None: "
        "steady.STEADY_MAX_EVALUATIONS, 2e7)"))
    memory_budget: int | None = Field(None, gt=0, description=(
        "bytes one run may allocate (None: half the machine's memory, shared by the pool "
        "workers and the live sessions in the server)"))
    max_body_bytes: int = Field(1 << 20, ge=1024, description="request body size before 413")
    max_jobs_per_client: int = Field(8, ge=1, description=(
        "unfinished jobs one client (its issued owner token) may hold"))
    max_jobs_per_address: int = Field(16, ge=1, description=(
        "unfinished jobs of one client address, whatever ids or tokens its requests bring"))
    live_controls: int = Field(64, ge=4, description=(
        "control messages waiting per live client before it is closed (1008)"))
    live_idle_s: float = Field(120.0, gt=0, description=(
        "a live session with nothing running and no message for this long is closed "
        "(never a shared one: its presenter ends it)"))
    presenter_slots: int = Field(0, ge=0, description=(
        "live slots kept for presenter pages (opened with present=1): a class opening the "
        "plain address cannot take the teacher's own"))
    share_grace_s: float = Field(600.0, gt=0, description=(
        "a shared session whose presenter's socket went is held this long for the presenter "
        "to come back (reload, network drop) with its token"))
    live_nice: int = Field(10, ge=0, le=19, description=(
        "nice value of each live simulation's threads (Linux): the server's event loop "
        "comes first, the simulations take what is left of the server's share"))
    session_nice: int = Field(0, ge=0, le=19, description=(
        "nice value crackscope serve gives its session, once its kernels are ready, where it "
        "leads one (Linux autogroup scheduling; scripts/serve.sh: 10): a browser on the same "
        "machine draws before the simulations, and other work comes first too (0: keep it)"))
    live_hold_s: float = Field(0.0, ge=0, le=1, description=(
        "a live run whose page has not drawn its last frames waits up to this long for it "
        "(0: it runs on regardless): it computes about one frame period per frame drawn"))
    live_max_s: float = Field(1800.0, gt=0, description=(
        "a live run pauses after running this long (resume to go on)"))
    max_live_per_client: int = Field(2, ge=1, description=(
        "live sessions and places in line of one client address"))
    allowed_origins: list[str] = Field(default_factory=list, description=(
        "Origins allowed on /ws/live besides the server's own (e.g. http://lab:8000)"))
    trusted_hosts: list[str] | None = Field(None, description=(
        "Host names served besides the loopback names on loopback (None: on loopback only "
        "those, on another address any); e.g. [\"lab.example\", \"*.school.example\"], "
        "[\"*\"]: any (docs/limits.md, DNS rebinding)"))
    job_history: int = Field(500, ge=1, description=(
        "ended jobs (done, failed, cancelled) the store keeps; older ones are deleted"))
    job_writes_per_s: float = Field(5.0, gt=0, description=(
        "submits and cancels per second one address may make (beyond the burst: 429)"))
    job_writes_burst: int = Field(40, ge=1, description=(
        "submits and cancels one address may make at once"))
    anchor_c: Path | None = Field(None, description=(
        "C source of the loop `crackscope bench --table` measures the kernel against"))
    pick_threads: bool = Field(True, description=(
        "a run's kernels take the thread count that steps fastest, measured while it runs "
        "(threads.py; false: numba's count)"))
    lease_s: float = Field(30.0, gt=0, description=(
        "how long the job lease of a server lasts without renewal (two servers, one database)"))
    # connections and the live side, per address (docs/limits.md)
    max_connections_per_address: int = Field(64, ge=1, description=(
        "open connections of one client address (its share of max_connections)"))
    header_timeout_s: float = Field(10.0, gt=0, description=(
        "an HTTP request or WebSocket handshake whose headers are not complete by then "
        "is closed"))
    live_wait_s: float = Field(900.0, gt=0, description=(
        "a place in line for a live slot is held this long at most (then: busy, 1013)"))
    max_shares_per_address: int = Field(2, ge=1, description=(
        "shared live sessions of one client address"))
    max_viewers_per_address: int = Field(16, ge=1, description=(
        "viewers of one shared session from one client address"))
    max_view_sizes: int = Field(4, ge=1, description=(
        "canvas size buckets encoded per shared session (a viewer gets the nearest)"))
    watch_misses_per_minute: int = Field(30, ge=1, description=(
        "unknown watch codes one client address may try per minute (then: refused for a "
        "while)"))

    def run_memory_budget(self) -> int:
        """``memory_budget``, else the machine's share for one of the server's runs side
        by side (pool workers and live sessions)."""
        from .footprint import default_memory_budget  # the lattice's modules load numba

        if self.memory_budget is not None:
            return self.memory_budget
        workers = self.workers or os.cpu_count() or 1
        return default_memory_budget(workers + self.max_live)

    @model_validator(mode="before")
    @classmethod
    def _from_environment(cls, given):
        env = {k.upper(): v for k, v in os.environ.items() if k.upper().startswith(ENV_PREFIX)}
        found = {}
        for name, f in cls.model_fields.items():
            text = env.get(ENV_PREFIX + name.upper())
            if text is not None:
                found[name] = _parse_env(text, f.annotation)
        return {**found, **(given or {})}

    @field_validator("live_accuracy")
    @classmethod
    def _an_accuracy_preset(cls, name: str) -> str:
        from .accuracy import get_accuracy  # it loads numba: a second at every start

        return get_accuracy(name).name


def _parse_env(text: str, annotation):
    """A list-valued field is JSON (``'["a", "b"]'``); every other is pydantic's from text."""
    kinds = {typing.get_origin(a) or a for a in (typing.get_args(annotation) or (annotation,))}
    if list in kinds or typing.get_origin(annotation) is list:
        try:
            return json.loads(text)
        except ValueError:
            return text  # pydantic then says the value is not a list
    return text


@lru_cache
def get_settings() -> Settings:
    """The process's settings, read once from the environment."""
    return Settings()
