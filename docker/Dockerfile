# crackscope: the web app (explorer + /api/jobs) and, with another command, a Dask
# scheduler or worker.  One image for all of them, so every process runs the same code
# (the code version is part of each stored point's identity key).
#
#   docker build -f docker/Dockerfile -t crackscope .
#   docker run -p 8000:8000 -v crackscope-data:/data crackscope
#
# Untested here: no Docker engine runs on the project's machines (see docs/jobs.md).
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    NUMBA_CACHE_DIR=/tmp/numba-cache \
    CRACKSCOPE_HOST=0.0.0.0 \
    CRACKSCOPE_PORT=8000 \
    CRACKSCOPE_DB_PATH=/data/crackscope.db

WORKDIR /app
COPY pyproject.toml README.md ./
COPY backend ./backend
# the explorer's page is package data (crackscope/frontend); dask: the compose workers
RUN pip install --upgrade pip && pip install ".[dask]" \
    && useradd --create-home --uid 1000 crackscope \
    && mkdir -p /data /tmp/numba-cache && chown crackscope /data /tmp/numba-cache

USER crackscope
VOLUME ["/data"]
EXPOSE 8000

# The first run in each container compiles the numba kernels into NUMBA_CACHE_DIR (minutes
# on 2 cores: docs/performance.md, "First start"); later runs in it load them in seconds.
CMD ["crackscope", "serve"]
