"""Sweeps as jobs: spec (SweepSpec), store (SQLite), executors (local pool, Dask), jobs
(the runner); ``crackscope sweep`` is ``crackscope.cli.sweep``.  See docs/jobs.md."""
