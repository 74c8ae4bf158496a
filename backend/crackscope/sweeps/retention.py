"""What bounds the job store: room in the queue (``QueueFull``) and the history of ended
jobs that it keeps (``prune``)."""

from __future__ import annotations


def check_room(db, max_active: int | None, submitter: str | None,
               max_per_submitter: int | None) -> None:
    """Raise QueueFull when ``max_active`` jobs are unfinished, or ``submitter`` holds
    ``max_per_submitter`` of them (inside the caller's transaction)."""
    if max_active is not None:
        (active,) = db.execute(
            "SELECT COUNT(*) FROM jobs WHERE status IN ('queued','running')").fetchone()
        if active >= max_active:
            raise QueueFull(active, max_active)
    if max_per_submitter is not None and submitter is not None:
        (mine,) = db.execute(
            "SELECT COUNT(*) FROM jobs WHERE status IN ('queued','running') "
            "AND submitter=?", (submitter,)).fetchone()
        if mine >= max_per_submitter:
            raise QueueFull(mine, max_per_submitter, submitter)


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
    def __init__(self, active: int, limit: int, client: str | None = None):
        if client is None:
            msg = (f"{active} jobs are queued or running; the limit is {limit} "
                   "(CRACKSCOPE_MAX_QUEUED_JOBS)")
        else:
            msg = (f"client {client[:64]!r} has {active} unfinished jobs; the limit per client "
                   f"is {limit} (CRACKSCOPE_MAX_JOBS_PER_CLIENT)")
        super().__init__(msg)
        self.active, self.limit, self.client = active, limit, client
