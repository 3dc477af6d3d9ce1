# One image for the API and the Dask scheduler/workers, so every worker runs the same code
# as the API that submits to it (Dask pickles tasks by reference to orbitdeck functions).
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    NUMBA_CACHE_DIR=/tmp/numba-cache

WORKDIR /app
# pinned dependencies first (cached layer), then the code
COPY backend/pyproject.toml backend/pyproject.toml
RUN mkdir -p backend/orbitdeck && touch backend/orbitdeck/__init__.py \
    && pip install ./backend && pip uninstall -y orbitdeck
COPY backend backend
COPY data data
COPY frontend frontend
# editable: the package finds data/ and frontend/ beside backend/ as in the repository
RUN pip install --no-deps -e ./backend

# /results: the result files volume shared by the API replicas (docker-compose.yml); /data: a single
# service's SQLite database. The PostgreSQL driver is psycopg's binary wheel (libpq inside): no apt packages.
RUN useradd --create-home --uid 1000 orbitdeck && mkdir -p /data /results && chown orbitdeck /data /results
USER orbitdeck

EXPOSE 8000 8786 8787
CMD ["python", "-m", "orbitdeck", "serve", "--host", "0.0.0.0", "--port", "8000"]
