"""Trade maps and inverse designs over real HTTP: cells as child jobs, a killed worker, a server
restart, cancel, exports; inverse design against a dense sweep, an impossible requirement, and a
deterministic re-run served from the cache."""

from __future__ import annotations

import csv
import io
import os
import time

import numpy as np
import pytest

from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job
from tests.api.conftest import Server

FINISHED = ("succeeded", "failed", "cancelled")


def control_base(preset: str = "thruster-nasa-457m", days: float = 0.25, degree: int = 4) -> dict:
    base = load_preset(preset)
    for k in ("title", "source", "notes"):
        base.pop(k, None)
    base.update(duration_days=days, name=None)
    base["gravity"] = {"model": "LP165P", "degree": degree, "order": degree}
    return base


def wait_study(client, kind: str, sid: str, timeout: float = 180.0, until=FINISHED) -> dict:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        st = client.get(f"/api/{kind}s/{sid}").json()
        if st["status"] in until:
            return st
        time.sleep(0.1)
    raise AssertionError(f"{kind} {sid} not finished: {st['status']} {st['message']}")


@pytest.fixture(scope="module")
def srv(tmp_path_factory):
    s = Server(tmp_path_factory.mktemp("studies")).start()
    yield s
    s.stop()


@pytest.fixture
def client(srv):
    with srv.client() as c:
        yield c


def mass_map(days: float, masses=(300.0, 1000.0, 3000.0)) -> dict:
    return {"kind": "trade", "map": "mass-thruster", "base": control_base(days=days), "masses_kg": list(masses),
            "thrusters": [{"thruster": "NEXT"}, {"thruster": "NASA-457M", "count": 1}]}


def test_mass_thruster_map_cells_are_child_jobs_with_verdicts_and_exports(client):
    r = client.post("/api/trades", json=mass_map(0.25))
    assert r.status_code == 202, r.text
    st = wait_study(client, "trade", r.json()["id"])
    assert st["status"] == "succeeded" and len(st["cells"]) == 6
    assert st["axes"] == {"masses_kg": [300.0, 1000.0, 3000.0], "thrusters": ["NEXT", "NASA-457M"]}
    by = {(c["parameters"]["thruster"], c["parameters"]["mass_kg"]): c for c in st["cells"]}
    for cell in st["cells"]:
        child = client.get(f"/api/jobs/{cell['job_id']}").json()
        assert child["status"] == "succeeded" and child["spec"]["propulsion"]["thruster"] == cell["parameters"]["thruster"]
        assert child["spec"]["propulsion"]["dry_mass_kg"] + child["spec"]["propulsion"]["propellant_kg"] == \
            pytest.approx(cell["parameters"]["mass_kg"])
        feas = client.get(f"/api/jobs/{cell['job_id']}/result").json()["feasibility"]
        assert cell["outcome"]["verdict"] == feas["verdict"]
        assert cell["outcome"]["propellant_per_year_kg"] == pytest.approx(feas["propellant_per_year_kg"])
    # NEXT (0.236 N) clears the 0.51 N per 1000 kg floor only below ≈462 kg
    assert by[("NEXT", 300.0)]["outcome"]["verdict"] == "feasible"
    assert by[("NEXT", 1000.0)]["outcome"]["verdict"] == "infeasible"
    assert any("physical floor" in t for t in by[("NEXT", 1000.0)]["outcome"]["reasons"])
    assert by[("NASA-457M", 1000.0)]["outcome"]["verdict"] == "feasible"
    rows = list(csv.DictReader(io.StringIO(client.get(f"/api/trades/{st['id']}/export/csv").text)))
    assert len(rows) == 6 and {r["outcome.verdict"] for r in rows} == {"feasible", "infeasible"}
    assert client.get(f"/api/trades/{st['id']}/export/json").json()["cells"][0]["job_id"] == st["cells"][0]["job_id"]
    assert client.get(f"/api/trades/{st['id']}/export/xls").status_code == 422


def test_bad_maps_are_refused_with_the_field(client):
    bad = mass_map(0.25)
    bad["thrusters"] = [{"thruster": "Warp-9"}]
    r = client.post("/api/trades", json=bad)
    assert r.status_code == 422 and r.json()["detail"][0]["loc"].startswith("thrusters")
    r = client.post("/api/trades", json={"kind": "trade", "map": "altitude-inclination",
                                         "altitudes_km": {"min": 10, "max": 5, "count": 3}})
    assert r.status_code == 422 and "altitudes_km" in r.json()["detail"][0]["loc"]
    assert client.get("/api/trades/0123456789abcdef").status_code == 404


def test_altitude_inclination_map_is_analytic_and_instant(client):
    t0 = time.monotonic()
    r = client.post("/api/trades", json={"kind": "trade", "map": "altitude-inclination"})
    st = client.get(f"/api/trades/{r.json()['id']}").json()
    assert st["status"] == "succeeded" and st["cells_count"] == 10_000 and time.monotonic() - t0 < 10
    assert np.asarray(st["thrust_floor_N"]).shape == (100, 100)
    assert len(client.get(f"/api/trades/{st['id']}/export/csv").text.splitlines()) == 10_001


def test_inclination_map_numeric_cells_check_the_natural_sun_synchronous_inclination(client):
    base = control_base(days=0.5, degree=2)
    base["gravity"]["order"] = 0
    base["perturbations"].update(earth=False, sun=False)
    r = client.post("/api/trades", json={"kind": "trade", "map": "inclination-thrust", "base": base,
                                         "numeric_inclinations_deg": [90.0], "numeric_duration_days": 0.5})
    st = wait_study(client, "trade", r.json()["id"])
    assert st["status"] == "succeeded"
    check = next(c for c in st["cells"] if c["check"] == "j2")
    assert check["parameters"]["i_deg"] == pytest.approx(st["analytic"]["curves"]["j2"]["sun_synchronous_inclination_deg"])
    assert check["outcome"]["drift_to_sun_synchronous"] == pytest.approx(1.0, abs=2e-3)
    polar = next(c for c in st["cells"] if c["parameters"]["i_deg"] == 90.0)
    curve = st["analytic"]["curves"]["j2"]
    k = st["analytic"]["inclinations_deg"].index(90.0)
    assert polar["outcome"]["thrust_floor_numeric_N"] == pytest.approx(curve["thrust_floor_N"][k], rel=2e-3)


def test_a_killed_worker_fails_its_cell_with_the_reason_and_the_others_finish(client):
    r = client.post("/api/trades", json=mass_map(2.0, masses=(300.0, 1000.0)))
    sid = r.json()["id"]
    end = time.monotonic() + 120
    victim = None
    while victim is None and time.monotonic() < end:
        st = client.get(f"/api/trades/{sid}").json()
        for cell in st["cells"]:
            if cell["job_id"]:
                job = client.get(f"/api/jobs/{cell['job_id']}").json()
                if job["status"] == "running" and job["progress"] > 0:
                    victim = cell
                    break
        time.sleep(0.05)
    assert victim is not None
    for pid in client.get("/api/health").json()["executor"]["worker_pids"]:
        os.kill(pid, 9)          # both workers: whatever they were running dies with them
    st = wait_study(client, "trade", sid)
    assert st["status"] == "succeeded"
    failed = [c for c in st["cells"] if c["status"] == "failed"]
    assert victim["label"] in [c["label"] for c in failed]
    assert 1 <= len(failed) <= 2 and all("worker process died" in c["error"] for c in failed)
    assert all(c["status"] == "succeeded" and c["outcome"]["verdict"] for c in st["cells"] if c not in failed)
    assert "failed" in st["message"]


def test_cancel_cancels_every_child(client):
    r = client.post("/api/trades", json=mass_map(20.0, masses=(500.0, 900.0, 1500.0)))
    sid = r.json()["id"]
    wait_study(client, "trade", sid, until=("running",))
    time.sleep(0.5)
    st = client.post(f"/api/trades/{sid}/cancel").json()
    st = wait_study(client, "trade", sid)
    assert st["status"] == "cancelled"
    end = time.monotonic() + 20
    while time.monotonic() < end:
        jobs = [client.get(f"/api/jobs/{c['job_id']}").json()["status"] for c in st["cells"] if c["job_id"]]
        if all(s in FINISHED for s in jobs):
            break
        time.sleep(0.1)
    assert jobs and all(s == "cancelled" for s in jobs)


def test_trade_map_resumes_after_a_server_restart(tmp_path):
    s = Server(tmp_path / "restart").start()
    try:
        with s.client() as c:
            sid = c.post("/api/trades", json=mass_map(1.0, masses=(400.0, 800.0))).json()["id"]
            end = time.monotonic() + 120
            while time.monotonic() < end:
                st = c.get(f"/api/trades/{sid}").json()
                if any(x["status"] == "succeeded" for x in st["cells"]):
                    break
                time.sleep(0.05)
            before = {x["job_id"]: x["status"] for x in st["cells"]}
            assert "succeeded" in before.values() and any(v != "succeeded" for v in before.values())
        s.kill9()
        s.start()
        with s.client() as c:
            st = wait_study(c, "trade", sid)
            assert st["status"] == "succeeded", st["message"]
            for x in st["cells"]:
                assert x["status"] == "succeeded" or x["error"]       # done, or failed with its reason
                if before.get(x["job_id"]) == "succeeded":
                    assert x["status"] == "succeeded"                 # finished cells are kept, not re-run
            assert sum(x["status"] == "succeeded" for x in st["cells"]) == 4
    finally:
        s.stop()


# ---- inverse design ---------------------------------------------------------------------------------
REQ = {"node_error_max_deg": 0.1, "inclination_error_max_deg": 0.05, "duration_days": 0.25}


def design(base: dict, req: dict = REQ, **kw) -> dict:
    return {"kind": "design", "base": base, "requirements": req,
            "variables": {"w3": {"low": 0.2, "high": 100.0, "log": True}}, "scan_points": 5, "max_trials": 16, **kw}


def test_inverse_design_lands_in_the_range_a_dense_sweep_finds(client):
    base = control_base()
    ok, bad = [], []
    for w3 in np.logspace(np.log10(0.2), 2, 14):     # the known answer, by brute force in this process
        spec = dict(base, controller=dict(base["controller"], weights=dict(base["controller"]["weights"], w3=float(w3))))
        f = run_job(spec)["feasibility"]
        meets = f["node_error_max_deg"] <= REQ["node_error_max_deg"] and \
            f["inclination_error_max_deg"] <= REQ["inclination_error_max_deg"] and f["verdict"] == "feasible"
        (ok if meets else bad).append(float(w3))
    w_ok = max(ok)
    w_bad = min(w for w in bad if w > w_ok)
    assert all(w < w_ok for w in ok if w != w_ok)          # one contiguous range below the boundary
    r = client.post("/api/designs", json=design(base))
    assert r.status_code == 202, r.text
    st = wait_study(client, "design", r.json()["id"])
    assert st["status"] == "succeeded" and st["result"] == "met", st["message"]
    best = st["trials"][st["best"]]
    assert w_ok <= best["values"]["w3"] <= w_bad, (w_ok, best["values"], w_bad)
    assert best["outcome"]["meets"] and best["outcome"]["node_error_max_deg"] <= 0.1
    assert all(t["outcome"]["propellant_kg"] >= best["outcome"]["propellant_kg"] for t in st["trials"]
               if t.get("outcome") and t["outcome"]["meets"])
    assert len(st["trials"]) <= 16 and any(t["stage"] == "optimizer" for t in st["trials"])
    # a deterministic re-run replays every trial from the result cache
    again = wait_study(client, "design", client.post("/api/designs", json=design(base)).json()["id"])
    assert all(t["cached"] for t in again["trials"]) and again["best"] == st["best"]
    assert again["trials"][again["best"]]["values"] == best["values"]
    rows = list(csv.DictReader(io.StringIO(client.get(f"/api/designs/{st['id']}/export/csv").text)))
    assert len(rows) == len(st["trials"]) and "outcome.margin" in rows[0]


def test_impossible_requirement_gives_the_no_setting_outcome_not_an_error(client):
    base = control_base("thruster-nstar-dawn")          # 0.09 N at 1000 kg: below the 0.51 N floor
    st = wait_study(client, "design", client.post("/api/designs", json=design(
        base, {**REQ, "node_error_max_deg": 0.001}, scan_points=3, max_trials=6)).json()["id"])
    assert st["status"] == "succeeded" and st["result"] == "none" and st["best"] is None
    assert st["message"].startswith("no setting meets the requirement with this thruster (NSTAR-Dawn)")
    closest = st["trials"][st["closest"]]
    assert closest["outcome"]["margin"] == max(t["outcome"]["margin"] for t in st["trials"])
    assert any("physical floor" in b for b in closest["outcome"]["blocking"])


def test_too_tight_requirement_with_a_capable_thruster_names_the_closest_trial(client):
    st = wait_study(client, "design", client.post("/api/designs", json=design(
        control_base(), {**REQ, "node_error_max_deg": 1e-4}, scan_points=3, max_trials=5)).json()["id"])
    assert st["status"] == "succeeded" and st["result"] == "none"
    closest = st["trials"][st["closest"]]
    assert not closest["outcome"]["blocking"] and closest["outcome"]["margin"] < 0      # the thruster could; no w3 does
    assert closest["outcome"]["margin"] == max(t["outcome"]["margin"] for t in st["trials"])
    assert "closest: w3 = " in st["message"] and "node error" in st["message"]


def test_design_without_a_thruster_or_with_unknown_variables_is_refused(client):
    base = control_base()
    r = client.post("/api/designs", json=design(base, variables={"w9": {"low": 1, "high": 2}}))
    assert r.status_code == 422 and "w9" in r.json()["detail"][0]["msg"]
    no_prop = dict(base)
    no_prop.pop("propulsion")
    r = client.post("/api/designs", json=design(no_prop))
    assert r.status_code == 422 and "propulsion" in r.json()["detail"][0]["msg"]


# ---- presets (data/presets/design-space), reduced -----------------------------------------------------
def test_design_space_presets_are_served_and_run_reduced(client):
    presets = {p["name"]: p for p in client.get("/api/design-space/presets").json()}
    assert set(presets) >= {"trade-mass-thruster-thesis", "trade-inclination-thrust-thesis", "design-thesis-nasa-457m"}
    mass = presets["trade-mass-thruster-thesis"]["request"]
    assert mass["base"]["initial"]["elements"]["a_km"] == 1837.4            # the thesis orbit
    mass = {**mass, "masses_kg": [150.0, 2000.0], "thrusters": mass["thrusters"][:2],
            "base": {**mass["base"], "duration_days": 0.1}}
    incl = presets["trade-inclination-thrust-thesis"]["request"]
    incl = {**incl, "numeric_inclinations_deg": [90.0], "numeric_duration_days": 0.1}
    des = presets["design-thesis-nasa-457m"]["request"]
    assert des["base"]["propulsion"]["thruster"] == "NASA-457M" and set(des["variables"]) == {"w3", "switch_latitude_deg"}
    des = {**des, "requirements": {**des["requirements"], "duration_days": 0.25}, "scan_points": 3, "max_trials": 9}
    ids = [("trade", client.post("/api/trades", json=mass).json()["id"]),
           ("trade", client.post("/api/trades", json=incl).json()["id"]),
           ("design", client.post("/api/designs", json=des).json()["id"])]
    out = [wait_study(client, kind, sid) for kind, sid in ids]
    assert all(st["status"] == "succeeded" for st in out), [st["message"] for st in out]
    assert [c["outcome"]["verdict"] for c in out[0]["cells"]] == ["feasible", "infeasible", "feasible", "infeasible"]
    curves = out[1]["analytic"]["curves"]
    assert 145.0 < curves["j2"]["sun_synchronous_inclination_deg"] < 145.4
    assert curves["zonal+earth+sun"]["sun_synchronous_inclination_deg"] < curves["j2"]["sun_synchronous_inclination_deg"]
    trials = out[2]["trials"]
    assert 3 <= len(trials) <= 9 and out[2]["result"] in ("met", "none")
    assert len({t["values"]["switch_latitude_deg"] for t in trials}) >= 2          # both variables searched
    assert all("periapsis_min" in t["outcome"]["margins"] for t in trials if t.get("outcome"))
