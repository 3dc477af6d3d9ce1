"""The watchdog's and the integrator guard's failure reasons name the cause and the time reached."""

from __future__ import annotations

from orbitdeck.execution.worker_common import integrator_failure, stall_failure, time_reached


def test_integrator_give_up_is_a_failure_with_the_time_reached():
    result = {"status": "stopped: step size became too small", "stats": {"t_final_s": 4321.5}}
    msg, diagnostic = integrator_failure(result)
    assert msg == "integrator stopped at t = 4321.5 s (0.0500 days): step size became too small"
    assert "floor" in diagnostic
    assert integrator_failure({"status": "succeeded"}) is None
    assert integrator_failure({"status": "impact at t = 10.0 s (0.0001 days)"}) is None  # a physical end


def test_stall_reason_names_the_limit_and_the_time_reached():
    msg, _ = stall_failure(300, {"duration_days": 2.0}, 0.25)
    assert msg.startswith("watchdog: no progress for 300 s; the job had reached t = 43200.0 s (0.5000 days, 25.0%")
    assert time_reached({"duration_s": 100.0}, 0.5) == "t = 50.0 s (0.0006 days, 50.0% of the span)"
    assert time_reached({"kind": "selftest"}, 0.5) == "50.0% of the span"
