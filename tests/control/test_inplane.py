"""Beyond the thesis (§7): in-plane weights on a and e arrest the periapsis decay (issue 3 §7b)."""

import numpy as np

from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job


def test_inplane_weights_arrest_the_periapsis_decay_against_the_uncontrolled_orbit():
    days = 3.0
    spec = load_preset("control-inplane-periapsis-hold")
    spec["duration_days"] = days
    ctl = run_job(spec)
    assert ctl["status"] == "succeeded"
    nat = {k: v for k, v in spec.items() if k not in ("controller", "title", "source", "notes")}
    nat["kind"] = "propagate"
    unc = run_job(nat)
    hp_c, hp_u = np.asarray(ctl["periapsis_alt_km"]), np.asarray(unc["periapsis_alt_km"])
    assert hp_c[0] == hp_u[0]
    drop_u = hp_u[0] - hp_u.min()
    drop_c = hp_c[0] - hp_c.min()
    assert drop_u > 4.0                   # lunar gravity: ≈6 km lower within 3 days uncontrolled
    assert drop_c < 0.3 * drop_u          # held
    # the plane is still held (the node/inclination terms are on) and it is low thrust
    assert ctl["summary"]["node_error_max_deg"] < 0.1
    assert ctl["thrust_max_N"] < 5.0
    # and the in-plane terms are what did it: without them the decay is the uncontrolled one
    spec["controller"]["weights"].update({"w_a": 0.0, "w_e": 0.0})
    plain = np.asarray(run_job(spec)["periapsis_alt_km"])
    assert plain[0] - plain.min() > 0.7 * drop_u
