# OrbitDeck for a team: `docker compose up --build`, then http://127.0.0.1:8001 or :8002 (either replica;
# put any HTTP load balancer in front of both for one address). PostgreSQL holds the jobs, the queue,
# the leases and the share links; the `orbitdeck-results` volume, mounted by both API replicas, holds the
# result files (every replica serves every result); the jobs run as tasks on the Dask cluster
# (scheduler + two workers) shared by both replicas. See README "Running it for a team".
# The same commands run without Docker in tests/api/test_compose_commands.py. Every command is
# `python -m …`: it runs the image's (or the venv's) interpreter, never whatever is first on PATH.
name: orbitdeck

x-image: &image
  build: .
  image: orbitdeck:latest
  restart: unless-stopped

x-api: &api
  <<: *image
  command: ["python", "-m", "orbitdeck", "serve", "--host", "0.0.0.0", "--port", "8000"]
  volumes:
    - orbitdeck-results:/results
  depends_on:
    postgres:
      condition: service_healthy
    dask-scheduler:
      condition: service_started
  healthcheck:
    test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health')"]
    interval: 10s
    timeout: 5s
    retries: 5

x-api-env: &api-env
  # change the password (here and in the postgres service) for anything but a trial on one machine
  DATABASE_URL: "postgresql://orbitdeck:orbitdeck@postgres:5432/orbitdeck"
  ORBITDECK_RESULTS_DIR: "/results"
  ORBITDECK_DASK_SCHEDULER: "tcp://dask-scheduler:8786"
  ORBITDECK_JOB_TIME_LIMIT_S: "3600"
  ORBITDECK_QUEUE_LIMIT: "1000"
  ORBITDECK_LEASE_S: "30"

services:
  postgres:
    image: postgres:15
    restart: unless-stopped
    environment:
      POSTGRES_USER: "orbitdeck"
      POSTGRES_PASSWORD: "orbitdeck"
      POSTGRES_DB: "orbitdeck"
    volumes:
      - orbitdeck-postgres:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "orbitdeck", "-d", "orbitdeck"]
      interval: 5s
      timeout: 5s
      retries: 10

  api-1:
    <<: *api
    environment:
      <<: *api-env
      ORBITDECK_REPLICA_ID: "api-1"
    ports:
      - "127.0.0.1:8001:8000"

  api-2:
    <<: *api
    environment:
      <<: *api-env
      ORBITDECK_REPLICA_ID: "api-2"
    ports:
      - "127.0.0.1:8002:8000"

  dask-scheduler:
    <<: *image
    command: ["python", "-m", "dask", "scheduler", "--host", "0.0.0.0", "--port", "8786", "--dashboard-address", ":8787"]
    ports:
      - "127.0.0.1:8787:8787"

  dask-worker-1:
    <<: *image
    command: ["python", "-m", "dask", "worker", "tcp://dask-scheduler:8786", "--nworkers", "1", "--nthreads", "1", "--name", "worker-1"]
    depends_on:
      - dask-scheduler

  dask-worker-2:
    <<: *image
    command: ["python", "-m", "dask", "worker", "tcp://dask-scheduler:8786", "--nworkers", "1", "--nthreads", "1", "--name", "worker-2"]
    depends_on:
      - dask-scheduler

volumes:
  orbitdeck-postgres:
  orbitdeck-results:
