# The web app, a Dask scheduler and two Dask workers, all from the same image (so they
# share the code).  The app sends sweep points to the scheduler
# (CRACKSCOPE_DASK_ADDRESS); the SQLite store lives in the app's volume.
#
#   docker compose -f docker/compose.yaml up --build
#   open http://localhost:8000/        (API docs at /docs)
#
# The app is published on 127.0.0.1 only; CRACKSCOPE_BIND=0.0.0.0 publishes it on every
# interface of the host (put it behind a proxy with TLS first).  The scheduler and the
# workers are reachable only on the compose network, and no Dask dashboard runs.
# tests/attack/test_compose.py starts these commands as plain processes on loopback.
#
# Untested here: no Docker engine runs on the project's machines (see docs/jobs.md).
name: crackscope

x-image: &image
  image: crackscope:latest
  build:
    context: ..
    dockerfile: docker/Dockerfile

services:
  web:
    <<: *image
    command: ["crackscope", "serve"]
    ports:
      - "${CRACKSCOPE_BIND:-127.0.0.1}:8000:8000"
    environment:
      CRACKSCOPE_HOST: 0.0.0.0
      CRACKSCOPE_PORT: "8000"
      CRACKSCOPE_DB_PATH: /data/crackscope.db
      CRACKSCOPE_DASK_ADDRESS: tcp://scheduler:8786
      CRACKSCOPE_MAX_QUEUED_JOBS: "32"
      CRACKSCOPE_MAX_POINTS_PER_JOB: "200"
    volumes:
      - crackscope-data:/data
    depends_on:
      - scheduler
      - worker-1
      - worker-2
    restart: unless-stopped

  scheduler:
    <<: *image
    command: ["dask", "scheduler", "--host", "0.0.0.0", "--port", "8786", "--no-dashboard"]
    restart: unless-stopped

  worker-1:
    <<: *image
    command: ["dask", "worker", "tcp://scheduler:8786", "--nworkers", "1",
              "--nthreads", "1", "--name", "worker-1", "--no-dashboard"]
    depends_on:
      - scheduler
    restart: unless-stopped

  worker-2:
    <<: *image
    command: ["dask", "worker", "tcp://scheduler:8786", "--nworkers", "1",
              "--nthreads", "1", "--name", "worker-2", "--no-dashboard"]
    depends_on:
      - scheduler
    restart: unless-stopped

volumes:
  crackscope-data:
