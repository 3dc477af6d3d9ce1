"""How a job is stored and run: the job store, the executors (local process pool, Dask), sweeps,
the result cache, the cost guard and the service façade the API uses."""
