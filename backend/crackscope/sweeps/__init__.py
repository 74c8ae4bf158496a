"""Sweeps as jobs: spec (SweepSpec), store (SQLite), executors (local pool, Dask), jobs
(the runner), cli (``crackscope sweep``).  See docs/jobs.md."""
