"""A trade map's cells run on Dask when the service has a scheduler (the sweep path's executor)."""

from __future__ import annotations

from tests.api.test_sweeps_dask import dask_server  # noqa: F401  (the LocalCluster-backed service fixture)
from tests.design.test_studies_api import mass_map, wait_study


def test_mass_thruster_map_on_dask_workers(dask_server):  # noqa: F811
    with dask_server.client() as c:
        assert c.get("/api/health").json()["executor"]["executor"] == "dask"
        st = wait_study(c, "trade", c.post("/api/trades", json=mass_map(0.1, masses=(300.0, 1000.0))).json()["id"])
        assert st["status"] == "succeeded" and all(cell["status"] == "succeeded" for cell in st["cells"])
        verdicts = {(x["parameters"]["thruster"], x["parameters"]["mass_kg"]): x["outcome"]["verdict"] for x in st["cells"]}
        assert verdicts[("NEXT", 300.0)] == "feasible" and verdicts[("NEXT", 1000.0)] == "infeasible"
