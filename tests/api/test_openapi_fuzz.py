"""Property-based requests from /openapi.json (schemathesis): no input gives a 5xx.

The fuzzed service is tightly limited (1 worker, 2 s per job, 4 jobs in the queue, a small
cost budget) so the valid specs schemathesis happens to generate cannot load the machine;
the same server checks that those limits answer as documented.
"""

from __future__ import annotations

import pytest
import schemathesis
from urllib.parse import quote, urlencode

from hypothesis import HealthCheck, Phase, assume, given, settings
from hypothesis.errors import Unsatisfiable
from schemathesis import GenerationMode

from tests.api.conftest import Server, submit, wait_for

MAX_EXAMPLES = 12


@pytest.fixture(scope="module")
def fuzz_server(tmp_path_factory):
    srv = Server(
        tmp_path_factory.mktemp("fuzz-service"),
        ORBITDECK_WORKERS=1,
        ORBITDECK_JOB_TIME_LIMIT_S=2,
        ORBITDECK_QUEUE_LIMIT=4,
        ORBITDECK_COST_BUDGET=50,
    ).start()
    yield srv
    srv.stop()


def test_no_server_errors(fuzz_server):
    """Every operation, positive and negative (schema-violating) cases: status < 500.

    (Driven through hypothesis directly: schemathesis' pytest plugin does not support pytest 9.)"""
    schema = schemathesis.openapi.from_url(fuzz_server.url + "/openapi.json")
    operations = [result.ok() for result in schema.get_all_operations()]
    assert len(operations) >= 15
    seen: list[tuple[str, int]] = []
    for operation in operations:
        for mode in (GenerationMode.POSITIVE, GenerationMode.NEGATIVE):

            @given(case=operation.as_strategy(generation_mode=mode))
            @settings(max_examples=MAX_EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck), database=None,
                      phases=[Phase.explicit, Phase.generate])
            def check(case):
                # uvicorn (h11) drops requests whose line + headers exceed 16 KiB before the app
                # sees them; such URLs are beyond what browsers and proxies carry (8 KiB) anyway
                head = len(quote(case.formatted_path)) + len(urlencode(case.query or {}, doseq=True))
                head += sum(len(str(k)) + len(quote(str(v))) for k, v in (case.headers or {}).items())
                assume(head < 8000)
                try:
                    response = case.call(timeout=30)
                except Exception as exc:  # a broken connection is a server failure too
                    raise AssertionError(f"{operation.label} {mode.name}: {case.formatted_path} {case.query} "
                                         f"{str(case.body)[:300]}: {exc!r}\n{fuzz_server.log_tail()}") from exc
                seen.append((operation.label, response.status_code))
                assert response.status_code < 500, (
                    f"{case.method} {case.formatted_path} {case.query} {str(case.body)[:300]}: "
                    f"{response.status_code} {response.text[:500]}"
                )

            try:
                check()
            except AssertionError:
                raise
            except Unsatisfiable:
                if mode is GenerationMode.POSITIVE:
                    raise
                # an operation without parameters or body has no schema-violating input
    assert len(seen) >= 10 * len(operations)
    with fuzz_server.client() as c:
        assert c.get("/api/health").json()["status"] == "ok"


def test_time_limit_fails_the_job_with_the_limit(fuzz_server):
    with fuzz_server.client() as c:
        job_id = submit(c, {"kind": "selftest", "steps": 100, "step_s": 0.1}, cache=False)
        job = wait_for(c, job_id, timeout=30)
        assert job["status"] == "failed" and "time limit of 2 s exceeded" in job["error"]["msg"]
        assert c.get("/api/health").json()["status"] == "ok"


def test_queue_limit_is_429_with_the_limit(fuzz_server):
    with fuzz_server.client() as c:
        codes = [
            c.post("/api/jobs", json={"kind": "selftest", "steps": 10, "step_s": 0.05, "value": v}, params={"cache": "false"})
            for v in range(6)
        ]
        assert [r.status_code for r in codes].count(202) <= 4
        refused = [r for r in codes if r.status_code == 429]
        assert refused and "limit of 4" in refused[0].json()["detail"]
        for r in codes:
            if r.status_code == 202:
                wait_for(c, r.json()["id"], timeout=30)
