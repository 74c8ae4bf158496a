"""What bounds the job store: room in the queue (``QueueFull``) and the history of ended
jobs that it keeps (``prune``)."""

from __future__ import annotations


def check_room(db, max_active: int | None, submitter: str | None,
               max_per_submitter: int | None, owner: str | None = None,
               max_per_owner: int | None = None) -> None:
    """Raise QueueFull when ``max_active`` jobs are unfinished, when ``owner`` (the hash of
    an issued token) holds ``max_per_owner`` of them, or ``submitter`` (the client's
    address: tokens and ids are free to mint, an address is not) ``max_per_submitter``
    (inside the caller's transaction)."""
    if max_active is not None:
        (active,) = db.execute(
            "SELECT COUNT(*) FROM jobs WHERE status IN ('queued','running')").fetchone()
        if active >= max_active:
            raise QueueFull(active, max_active)
    if max_per_owner is not None and owner is not None:
        (mine,) = db.execute(
            "SELECT COUNT(*) FROM jobs WHERE status IN ('queued','running') "
            "AND owner=?", (owner,)).fetchone()
        if mine >= max_per_owner:
            raise QueueFull(mine, max_per_owner, "this client")
    if max_per_submitter is not None and submitter is not None:
        (mine,) = db.execute(
            "SELECT COUNT(*) FROM jobs WHERE status IN ('queued','running') "
            "AND submitter=?", (submitter,)).fetchone()
        if mine >= max_per_submitter:
            raise QueueFull(mine, max_per_submitter, submitter, per="address")


def prune(db, keep_ended: int) -> None:
    """Delete the oldest ended jobs beyond ``keep_ended``, with their points that hold no
    result and belong to no other job (inside the caller's transaction).  The count and
    the walk use the partial index on ``finished_at``."""
    (ended,) = db.execute("SELECT COUNT(*) FROM jobs WHERE finished_at IS NOT NULL "
                          "AND status IN ('done','failed','cancelled')").fetchone()
    if ended <= keep_ended:
        return
    old = [r[0] for r in db.execute(
        "SELECT id FROM jobs WHERE finished_at IS NOT NULL AND status IN "
        "('done','failed','cancelled') ORDER BY finished_at LIMIT ?",
        (ended - keep_ended,))]
    for jid in old:
        keys = [r[0] for r in db.execute("SELECT point_key FROM job_points WHERE job_id=?",
                                         (jid,))]
        db.execute("DELETE FROM job_points WHERE job_id=?", (jid,))
        db.execute("DELETE FROM job_clients WHERE job_id=?", (jid,))
        db.execute("DELETE FROM jobs WHERE id=?", (jid,))
        db.executemany("DELETE FROM points WHERE key=? AND result IS NULL AND NOT EXISTS "
                       "(SELECT 1 FROM job_points WHERE point_key=?)",
                       [(k, k) for k in keys])


class QueueFull(Exception):
    def __init__(self, active: int, limit: int, client: str | None = None,
                 per: str = "client"):
        if client is None:
            msg = (f"{active} jobs are queued or running; the limit is {limit} "
                   "(CRACKSCOPE_MAX_QUEUED_JOBS)")
        else:
            who = client if per == "client" else f"address {client.removeprefix('ip:')[:64]}"
            msg = (f"{who} has {active} unfinished jobs; the limit per {per} is {limit} "
                   f"(CRACKSCOPE_MAX_JOBS_PER_{per.upper()})")
        super().__init__(msg)
        self.active, self.limit, self.client = active, limit, client
