"""``orbitdeck report design --quick``: its floors and verdicts against independent computations."""

import json
import math

import pytest

from orbitdeck.propulsion import catalog
from orbitdeck.reports import generate_report

MU, A = 4902.801056, 1837.4
SS = math.radians(0.9856) / 86400.0


def test_design_report_numbers_are_computed_by_the_run(tmp_path):
    md = generate_report("design", tmp_path, quick=True).read_text()
    data = json.loads((tmp_path / "design.json").read_text())
    floor_1000 = 0.5 * math.pi * 1000.0 * math.sqrt(MU / A) * 1000.0 * SS        # (π/2) m v Ω̇_ss, polar orbit
    assert f"| thrust floor at 1000 kg [N] | {floor_1000:.4g} |" in md
    assert f"| Δv floor [m/s per year] | {math.sqrt(MU / A) * 1000 * SS * 365.25 * 86400:.4g} |" in md
    assert data["days"] == 0.5
    for name, entry in data["thrusters"].items():
        f, s = entry["feasibility"], entry["summary"]
        wet = f["thrust_floor_N"] / f["thrust_floor_per_kg_N"]
        assert f["thrust_floor_N"] == pytest.approx(floor_1000 * wet / 1000.0, rel=2e-3)   # e = 0.0013
        physics_ok = f["thrust_available_N"] >= f["thrust_floor_N"]
        assert ("physics" not in {r["limit"] for r in f["reasons"]}) == physics_ok, name
        assert s["thrust_max_N"] <= f["thrust_available_N"] * (1 + 1e-9)              # capped runs
        assert f["propellant_per_year_kg"] == pytest.approx(s["propellant_kg"] / 0.5 * 365.25, rel=1e-9)
        row = f"| {f['thruster']} | {wet:.4g} |"
        assert row in md, row
    # the weakest thrusters are below the floor at 1000 kg, the NASA-457M is far above it
    assert catalog()["NSTAR-Dawn"].thrust_max_N < floor_1000 < catalog()["NASA-457M"].thrust_max_N
    assert data["thrusters"]["thruster-nstar-dawn"]["feasibility"]["verdict"] == "infeasible"
    assert data["thrusters"]["thruster-nasa-457m"]["feasibility"]["verdict"] == "feasible"
    assert data["thrusters"]["thruster-next-450kg"]["feasibility"]["verdict"] == "feasible"


def test_design_report_light_section(tmp_path):
    generate_report("design", tmp_path, quick=True)
    light = json.loads((tmp_path / "design.json").read_text())["lighting"]
    nm, dd = light["power-noon-midnight-nasa-457m"], light["power-dawn-dusk-nasa-457m"]
    r = 1837.4
    # noon-midnight, β ≈ 6°: time in shadow ≈ the cylindrical fraction asin(sqrt(R² − r² sin²β)/(r cos β))/π
    b = math.radians(nm["lighting"]["beta_target_deg"])
    cyl = math.asin(math.sqrt(1737.4**2 - (r * math.sin(b)) ** 2) / (r * math.cos(b))) / math.pi
    assert nm["lighting"]["shadow_time_fraction"] == pytest.approx(cyl, abs=0.01)
    assert nm["feasibility"]["thrust_availability"] < 1.0 - 0.9 * cyl
    # dawn-dusk, β ≈ 84° > asin(R/r) ≈ 71°: never in shadow, the thruster always has its power
    assert dd["eclipses"] == 0 and dd["feasibility"]["thrust_availability"] == 1.0
    # with the battery the thruster also runs in the shadow: it can run more of the time, the battery closes its
    # energy balance and the thruster never drew it below the reserve (the bus may use the reserve)
    bt = light["power-noon-midnight-battery-nasa-457m"]
    assert bt["feasibility"]["runnable_fraction"] > nm["feasibility"]["runnable_fraction"] + 0.5 * cyl
    eb = bt["energy_balance"]
    assert abs(eb["balance_error_Wh"]) < 1e-6 * eb["stored_Wh"] and 0.0 < eb["soc_min_reached"] <= 1.0
    assert eb["unserved_Wh"] == 0.0
