"""Issue 9 over real HTTP: each request of the issue's "Why" gets a 4xx naming the field and the
limit (or completes within its budget); limits that bound memory; atomic queue limit; streaming
body limit; cross-site protection, security headers and the optional API token; sanitized text."""

from __future__ import annotations

import json
import shutil
import socket
import time
from concurrent.futures import ThreadPoolExecutor

import psutil
import pytest

from orbitdeck.jobs.presets import load_preset
from tests.api.conftest import Server, submit, wait_for

ELEMENTS = {"a_km": 1837.4, "e": 0.0013, "i_deg": 90, "raan_deg": 45, "argp_deg": 45, "nu_deg": 0}


def propagate(**changes) -> dict:
    return {"kind": "propagate", "duration_days": 0.05, "gravity": {"degree": 4, "order": 4},
            "perturbations": {"ephemeris": "analytic"}, "initial": {"elements": dict(ELEMENTS)}, **changes}


def refused(r, loc: str, *needles: str) -> dict:
    assert r.status_code == 422, (r.status_code, r.text[:500])
    errors = r.json()["detail"]
    err = next((e for e in errors if e["loc"] == loc), None)
    assert err is not None, errors
    for needle in needles:
        assert needle in err["msg"], err
    return err


# ---- 2. result-size budget --------------------------------------------------------------------
def test_issue_result_blow_up_spec_is_refused_naming_the_step_that_fits(client):
    spec = {"kind": "propagate", "duration_days": 5, "output_step_s": 1, "gravity": {"degree": 10, "order": 10},
            "initial": {"elements": dict(ELEMENTS)}}
    err = refused(client.post("/api/jobs", json=spec), "output_step_s", "432,001 samples", "200,000",
                  "output_step_s >= 3 s")
    assert err["value"] == 1
    spec["output_step_s"] = 3  # the step the message names fits
    body = client.post("/api/jobs", json={**spec, "duration_days": 0.01}).status_code  # (short, to run it)
    assert body == 202


# ---- 3. jobs that never progress ---------------------------------------------------------------
def test_tiny_max_step_is_refused_with_floor_and_step_budget(client):
    refused(client.post("/api/jobs", json=propagate(integrator={"max_step_s": 1e-300})), "integrator.max_step_s",
            "0.1 <= max_step_s")
    err = refused(client.post("/api/jobs", json=propagate(duration_days=20, integrator={"max_step_s": 0.15})),
                  "integrator.max_step_s", "10,000,000 steps", "max_step_s >=")
    assert err["value"] == 0.15


@pytest.mark.parametrize("r_km", [[1e308, 1e308, 0], [1e200, 0, 0]])
def test_huge_cartesian_state_is_refused(client, r_km):
    spec = propagate(initial={"cartesian": {"r_km": r_km, "v_kms": [0, 0, 0]}})
    refused(client.post("/api/jobs", json=spec), "initial.cartesian.r_km", "allowed", "200000 km")


def test_stalled_job_is_failed_by_the_watchdog_with_the_time_reached(watchdog_server):
    with watchdog_server.client() as c:
        job_id = submit(c, {"kind": "selftest", "steps": 4, "step_s": 8.0}, cache=False)
        t0 = time.monotonic()
        job = wait_for(c, job_id, timeout=30)
        assert job["status"] == "failed", job
        assert time.monotonic() - t0 < 20  # long before the 8 s x 4 run (and the time limit) ends
        msg = job["error"]["msg"]
        assert "no progress for" in msg and "watchdog" in msg and "reached" in msg, msg
        # the worker is free again at once
        again = submit(c, {"kind": "selftest", "steps": 3, "step_s": 0.0}, cache=False)
        assert wait_for(c, again, timeout=30)["status"] == "succeeded"


@pytest.fixture(scope="module")
def watchdog_server(tmp_path_factory):
    srv = Server(tmp_path_factory.mktemp("watchdog"), ORBITDECK_WORKERS=1, ORBITDECK_JOB_STALL_S=3).start()
    yield srv
    srv.stop()


# ---- 4. no 500s --------------------------------------------------------------------------------
@pytest.mark.parametrize("law", [{}, []])
def test_formation_law_object_or_array_is_422(client, law):
    refused(client.post("/api/jobs", json={"kind": "formation", "law": law}), "law", "must be one of")
    sweep = {"base": {"kind": "formation", "law": law}, "path": "duration_orbits", "values": [1, 2]}
    r = client.post("/api/sweeps", json=sweep)
    assert r.status_code == 422 and "law" in r.text, r.text


@pytest.mark.parametrize("body", [
    {"kind": "formation", "duration_orbits": 55009.7, "law": "pco", "target": {"central_body": "moon", "mu_km3_s2": 5e-324}},
    {"kind": "formation", "law": "forced-circular", "params": {}, "samples": 59,
     "target": {"central_body": "moon", "mu_km3_s2": 5e-324}},
])
def test_values_that_break_a_computation_are_422(client, body):
    """Found by benchmarks/fuzz_gate.py: a denormal GM made the formation spec divide by zero; now refused at
    the field (GM >= 1 km³/s²)."""
    refused(client.post("/api/jobs", json=body), "target.mu_km3_s2", "1 <= value")
    r = client.post("/api/sweeps", json={"base": body, "path": "duration_orbits", "values": [1, 2]})
    assert r.status_code == 422, r.text


def test_kind_object_is_422(client):
    refused(client.post("/api/jobs", json={"kind": {}}), "kind")


@pytest.mark.parametrize(
    "initial, events, loc",
    [
        ({"cartesian": {"r_km": ["NaN", 0, 2000], "v_kms": [0, 1.6, 0]}}, None, "initial.cartesian.r_km[0]"),
        ({"cartesian": {"r_km": [0, 0, 2000], "v_kms": [0, "Infinity", 0]}}, None, "initial.cartesian.v_kms[1]"),
        (None, {"rotating_nodes_deg": ["-Infinity"]}, "events.rotating_nodes_deg[0]"),
        (None, {"latitudes_deg": ["NaN"]}, "events.latitudes_deg[0]"),
    ],
)
def test_non_finite_numbers_are_422(client, initial, events, loc):
    spec = propagate()
    if initial:
        spec["initial"] = initial
    if events:
        spec["events"] = events
    refused(client.post("/api/jobs", json=spec), loc, "finite")


def test_deeply_nested_json_is_422_before_parsing(client):
    for depth in (973, 1000, 1023, 5000):
        body = b'{"kind": "propagate", "name": ' + b"[" * depth + b"]" * depth + b"}"
        r = client.post("/api/jobs", content=body, headers={"content-type": "application/json"})
        err = refused(r, "(body)", "nested too deeply", "depth <= 32")
        assert err["value"] == f"nesting depth {depth + 1}"  # the outer object counts
    sweep = b'{"base": ' + b"[" * 1000 + b"]" * 1000 + b"}"
    r = client.post("/api/sweeps", content=sweep, headers={"content-type": "application/json"})
    assert r.status_code == 422


def test_gravity_model_names_are_validated_without_server_paths(client):
    r = client.post("/api/jobs", json=propagate(gravity={"model": "x" * 300, "degree": 4, "order": 4}))
    refused(r, "gravity.model", "at most 64 characters")
    r = client.post("/api/jobs", json=propagate(gravity={"model": "README.md", "degree": 4, "order": 4}))
    assert r.status_code == 422 and "unknown gravity model 'README.md'" in r.text
    assert "/data/" not in r.text and str(__file__).split("/tests/")[0] not in r.text
    r = client.post("/api/jobs", json=propagate(gravity={"model": "../data/gravity/jgl165p1.sha", "degree": 4, "order": 4}))
    refused(r, "gravity.model", "pattern")


def test_bool_is_no_number(client):
    refused(client.post("/api/jobs", json=propagate(gravity={"degree": True, "order": 0})), "gravity.degree",
            "integer, not a boolean")
    refused(client.post("/api/jobs", json=propagate(duration_days=True)), "duration_days", "not a boolean")
    refused(client.post("/api/jobs", json={"kind": "formation", "law": "pco", "duration_orbits": True}),
            "duration_orbits", "not a boolean")


@pytest.mark.parametrize("path", ["/static/%00", "/static/" + "a" * 300, "/vendor/viser/" + "b" * 300,
                                  "/static/" + "c/" * 200 + "x.js", "/vendor/viser/%00.js"])
def test_odd_static_paths_are_404(client, path):
    r = client.get(path)
    assert r.status_code == 404, (path, r.status_code, r.text[:200])


def test_result_folder_gone_is_410_everywhere(client, server):
    job_id = submit(client, {"kind": "selftest", "steps": 20, "step_s": 0.0, "value": 77.5}, cache=False)
    assert wait_for(client, job_id)["status"] == "succeeded"
    folder = next((server.root / "results").glob(f"*/{job_id}"))
    shutil.rmtree(folder)
    token = client.post(f"/api/jobs/{job_id}/share").json()["token"]
    for path in (f"/api/jobs/{job_id}/result", f"/api/jobs/{job_id}/result?max_points=5",
                 f"/api/jobs/{job_id}/export/csv", f"/api/jobs/{job_id}/export/oem",
                 f"/api/jobs/{job_id}/export/json", f"/api/jobs/{job_id}/scene.viser",
                 f"/api/share/{token}/result", f"/api/share/{token}/export/oem", f"/api/share/{token}/scene.viser"):
        r = client.get(path)
        assert r.status_code == 410, (path, r.status_code, r.text[:300])
        assert "no longer on the server" in r.json()["detail"] and job_id not in r.json()["detail"]
    assert client.get(f"/api/jobs/{job_id}/export/spec").status_code == 200  # the spec is still there
    # the cache does not serve the lost result: the same spec runs again
    again = submit(client, {"kind": "selftest", "steps": 20, "step_s": 0.0, "value": 77.5})
    assert wait_for(client, again)["status"] == "succeeded"
    assert client.get(f"/api/jobs/{again}/result").json()["total"] == 77.5 * 20


# ---- 5. atomic queue limit ---------------------------------------------------------------------
def test_queue_limit_holds_under_concurrent_submissions(tmp_path_factory, database_url):
    srv = Server(tmp_path_factory.mktemp("queue"), database_url, ORBITDECK_WORKERS=0, ORBITDECK_QUEUE_LIMIT=1000).start()
    try:
        values = list(range(1100))
        chunks = [values[k::32] for k in range(32)]  # 1,100 submissions from 32 threads

        def post(chunk):
            with srv.client() as c:
                return [c.post("/api/jobs", json={"kind": "selftest", "steps": 1, "value": float(v)},
                               params={"cache": "false"}).status_code for v in chunk]
        with ThreadPoolExecutor(32) as pool:
            codes = [code for chunk in pool.map(post, chunks) for code in chunk]
        assert len(codes) == 1100 and set(codes) <= {202, 429}, set(codes)
        assert codes.count(202) == 1000
        with srv.client() as c:
            assert c.get("/api/health").json()["active_jobs"] == 1000
    finally:
        srv.stop()


# ---- 6. body size while streaming ----------------------------------------------------------------
def test_huge_chunked_body_is_refused_early_without_buffering(server):
    host, port = server.url.removeprefix("http://").split(":")
    proc = psutil.Process(server.proc.pid)
    rss_before = proc.memory_info().rss
    chunk = b"[" + b"0," * 500_000 + b"0]"  # ~1 MB
    frame = f"{len(chunk):x}\r\n".encode() + chunk + b"\r\n"
    sent = 0
    t0 = time.monotonic()
    with socket.create_connection((host, int(port)), timeout=10) as sock:
        sock.sendall(b"POST /api/jobs HTTP/1.1\r\nHost: " + f"{host}:{port}".encode()
                     + b"\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n")
        sock.setblocking(False)
        response = b""
        while sent < 300_000_000 and time.monotonic() - t0 < 30:
            try:
                response += sock.recv(65536)
                if b"\r\n\r\n" in response:
                    break
            except BlockingIOError:
                pass
            try:
                sent += sock.send(frame)
            except BlockingIOError:
                time.sleep(0.001)
            except (BrokenPipeError, ConnectionResetError):
                break
        sock.setblocking(True)

        def complete(data: bytes) -> bool:
            head, sep, body = data.partition(b"\r\n\r\n")
            length = [ln.split(b":")[1] for ln in head.lower().split(b"\r\n") if ln.startswith(b"content-length:")]
            return bool(sep) and bool(length) and len(body) >= int(length[0])

        try:
            while not complete(response):
                data = sock.recv(65536)
                if not data:
                    break
                response += data
        except (ConnectionResetError, OSError):
            pass
    assert response.startswith(b"HTTP/1.1 413"), response[:300]
    assert b"allowed at most 1000000 bytes" in response
    assert sent < 20_000_000, sent  # refused after ~1 MB, not after 300 MB
    assert proc.memory_info().rss - rss_before < 50_000_000
    with server.client() as c:  # declared too large: refused before any byte is read
        r = c.post("/api/jobs", content=b"x" * 1_000_001, headers={"content-type": "application/json"})
        assert r.status_code == 413 and "1000001 bytes" in r.json()["detail"]


# ---- 7. cross-site protection, headers, API token ----------------------------------------------
def test_state_changing_requests_need_json_and_same_origin(client, server):
    job_id = submit(client, {"kind": "selftest", "steps": 2000, "step_s": 0.01}, cache=False)
    body = json.dumps({"kind": "selftest", "steps": 1})
    r = client.post("/api/jobs", content=body, headers={"content-type": "text/plain"})
    assert r.status_code == 415 and "application/json" in r.json()["detail"]
    r = client.post(f"/api/jobs/{job_id}/cancel", content=b"x", headers={"content-type": "text/plain"})
    assert r.status_code == 415
    r = client.post(f"/api/jobs/{job_id}/cancel", headers={"content-type": "text/plain"})
    assert r.status_code == 415
    for origin in ("http://evil.example", "null", server.url.replace("127.0.0.1", "localhost")):
        r = client.post("/api/jobs", content=body, headers={"content-type": "application/json", "origin": origin})
        assert r.status_code == 403 and "cross-site" in r.json()["detail"], origin
        r = client.post(f"/api/jobs/{job_id}/cancel", headers={"origin": origin})
        assert r.status_code == 403
    r = client.post("/api/jobs", content=body, headers={"content-type": "application/json", "sec-fetch-site": "cross-site"})
    assert r.status_code == 403
    assert client.get(f"/api/jobs/{job_id}").json()["status"] in ("queued", "running")
    # the dashboard's own requests: same origin, JSON body; bodyless cancel
    r = client.post("/api/jobs", content=body, headers={"content-type": "application/json; charset=utf-8",
                                                        "origin": server.url})
    assert r.status_code == 202
    r = client.post(f"/api/jobs/{job_id}/cancel", headers={"origin": server.url})
    assert r.status_code == 200 and r.json()["status"] == "cancelled"


def test_dns_rebinding_host_is_refused(client, server):
    port = server.url.rsplit(":", 1)[1]
    for host in (f"evil.example:{port}", "evil.example", f"127.0.0.1.nip.io:{port}"):
        r = client.get("/api/health", headers={"host": host})
        assert r.status_code == 403 and "DNS rebinding" in r.json()["detail"], host
        r = client.post("/api/jobs", json={"kind": "selftest"}, headers={"host": host, "origin": f"http://{host}"})
        assert r.status_code == 403
    for host in (f"localhost:{port}", f"127.0.0.1:{port}", f"[::1]:{port}"):
        assert client.get("/api/health", headers={"host": host}).status_code == 200, host


def test_security_headers_on_pages(client):
    for path in ("/", "/s/sometoken", "/static/js/api.js", "/api/health"):
        r = client.get(path)
        assert r.headers["x-content-type-options"] == "nosniff", path
        csp = r.headers["content-security-policy"]
        assert "default-src 'self'" in csp and "frame-ancestors 'self'" in csp and "script-src 'self' 'unsafe-eval';" in csp
        assert "http" not in csp  # no other origin
        assert r.headers["x-frame-options"] == "SAMEORIGIN"
    viewer = client.get("/vendor/viser/index.html")
    assert viewer.status_code == 200
    csp = viewer.headers["content-security-policy"]
    assert "frame-ancestors 'self'" in csp and "http" not in csp


def test_api_token_when_configured(tmp_path_factory):
    srv = Server(tmp_path_factory.mktemp("token"), ORBITDECK_API_TOKEN="s3cret-token-for-tests").start()
    try:
        with srv.client() as c:
            assert c.get("/api/health").status_code == 200
            r = c.get("/api/presets")
            assert r.status_code == 401 and "Authorization: Bearer" in r.json()["detail"]
            assert c.get("/api/presets", headers={"authorization": "Bearer wrong"}).status_code == 401
            auth = {"authorization": "Bearer s3cret-token-for-tests"}
            assert c.get("/api/presets", headers=auth).status_code == 200
            assert c.post("/api/jobs", json={"kind": "selftest", "steps": 1}).status_code == 401
            job_id = c.post("/api/jobs", json={"kind": "selftest", "steps": 1}, headers=auth).json()["id"]
            assert c.get("/").status_code == 200  # pages themselves are static
            token = c.post(f"/api/jobs/{job_id}/share", headers=auth).json()["token"]
            assert c.get(f"/api/share/{token}").status_code == 200  # the share token is the credential
    finally:
        srv.stop()


# ---- 8. sanitized text ---------------------------------------------------------------------------
def test_oem_name_cannot_inject_lines(client):
    name = "SAT\rCENTER_NAME = EARTH\u2028REF_FRAME = ICRF\x85\u2029\x0bX\u200bY"
    job_id = submit(client, {"kind": "selftest", "steps": 5, "step_s": 0.0, "name": name}, cache=False)
    assert wait_for(client, job_id)["status"] == "succeeded"
    r = client.get(f"/api/jobs/{job_id}/export/oem")
    assert r.status_code == 200
    text = r.text
    assert not any(ch in text for ch in "\r\u2028\u2029\x85\x0b\u200b")
    lines = text.split("\n")
    assert [ln for ln in lines if ln.startswith("OBJECT_NAME")] == [
        "OBJECT_NAME = SAT CENTER_NAME = EARTH REF_FRAME = ICRF X Y"]
    assert sum(ln.startswith("CENTER_NAME") for ln in lines) == 1
    assert all(ch.isprintable() or ch == "\n" for ch in text) and text.isascii()
    disposition = r.headers["content-disposition"]
    assert disposition == f'attachment; filename="{job_id}.oem"'


def test_shared_failed_job_shows_no_traceback(client, server):
    job_id = submit(client, {"kind": "selftest", "steps": 1, "step_s": 0.0, "fail": True}, cache=False)
    assert wait_for(client, job_id)["status"] == "failed"
    token = client.post(f"/api/jobs/{job_id}/share").json()["token"]
    for path in (f"/api/share/{token}", f"/api/share/{token}/result"):
        text = client.get(path).text
        assert "Traceback" not in text and str(server.root) not in text and "/backend/" not in text


# ---- 9. cost guard for every kind ----------------------------------------------------------------
def test_control_and_formation_go_through_the_cost_guard(tmp_path_factory):
    srv = Server(tmp_path_factory.mktemp("cost"), ORBITDECK_WORKERS=0, ORBITDECK_COST_BUDGET=1000).start()
    try:
        with srv.client() as c:
            control = load_preset("thesis-fig-5.22-50-day")
            refused(c.post("/api/jobs", json=control), "duration_days", "cost guard", "control")
            formation = load_preset("paper-sun-tracking")
            refused(c.post("/api/jobs", json=formation), "duration_s", "cost guard")
            small = load_preset("paper-pco")
            assert c.post("/api/jobs", json=small).status_code == 202
    finally:
        srv.stop()
