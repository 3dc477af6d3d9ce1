"""Power model (issue 16 §3-4): the battery's state of charge and energy balance, the Isp following the power,
body-fixed arrays, Controller B windows in shadow, and the duty cycle the light allows in the verdict."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orbitdeck.control import cost as C
from orbitdeck.control.battery import merge, track
from orbitdeck.control.power import (CP_SIZE, mass_rate_factor, operating_point_at_thrust, power_params,
                                     thrust_fraction_at_power)
from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job
from orbitdeck.jobs.specs import SpecError, parse_spec

BATTERY = {"capacity_Wh": 6000.0, "charge_efficiency": 0.9, "discharge_efficiency": 0.8, "soc_min": 0.3,
           "soc_initial": 1.0, "charge_power_max_W": 1500.0, "thruster_power_kW": 10.0}


def test_battery_track_against_closed_form_energies():
    """1 h at −1 kW from full, then 2 h at +2 kW with a 1.5 kW charger: every account in closed form."""
    t = np.linspace(0.0, 3 * 3600.0, 3 * 3600 + 1)
    net = np.where(t < 3600.0, -1.0, 2.0)
    net[3600] = -1.0                                  # the step exactly at a sample
    tr = track(t, net, np.zeros(len(t), bool), 6000.0, BATTERY)
    taken = 1000.0 / 0.8                              # Wh out of storage for 1 kWh delivered
    e_low = 6000.0 - taken
    assert tr.taken_Wh == pytest.approx(taken, rel=1e-3) and tr.delivered_Wh == pytest.approx(1000.0, rel=1e-3)
    assert tr.energy_Wh.min() == pytest.approx(e_low, rel=1e-3)
    # recharge at 0.9 × 1.5 kW until full again, the rest of the surplus shunted
    t_full = taken / (0.9 * 1500.0) * 3600.0
    k_full = int(np.argmax(tr.energy_Wh[3600:] >= 6000.0 - 1e-9)) + 3600
    assert t[k_full] - 3600.0 == pytest.approx(t_full, abs=2.0)
    assert tr.stored_Wh == pytest.approx(taken, rel=1e-3) and tr.charge_drawn_Wh == pytest.approx(taken / 0.9, rel=1e-3)
    # charge in = discharge out / efficiency: storage returns to full, the balance closes
    bal = merge([tr])
    assert bal["energy_end_Wh"] == pytest.approx(6000.0) and abs(bal["balance_error_Wh"]) < 1e-12 * 6000.0 * len(t)
    assert bal["stored_Wh"] == pytest.approx(bal["delivered_Wh"] / 0.8, rel=1e-3)
    assert tr.empty_at_s is None and tr.reserve_reached_s is None   # the thrusters never drew it


@pytest.fixture(scope="module")
def battery_run():
    spec = load_preset("thruster-nasa-457m")
    spec["duration_days"] = 0.3
    spec["propulsion"]["power"] = {"array_power_1au_kW": 80.0, "bus_load_W": 500.0, "battery": BATTERY}
    return run_job(spec)


def test_battery_runs_the_thruster_in_shadow_down_to_the_reserve(battery_run):
    r = battery_run
    assert r["status"] == "succeeded", r["status"]
    p = r["power"]
    soc, bat = np.asarray(p["soc"]), np.asarray(p["from_battery"])
    arrays, used = np.asarray(p["array_power_W"]), np.asarray(p["thruster_power_used_W"])
    F = np.asarray(r["thrust_dense"]["thrust_N"])
    assert 0.0 <= soc.min() and soc.max() <= 1.0 + 1e-12
    # the thruster runs on the battery in full shadow (arrays 0 W), never above its allowance, never below the reserve
    on_battery = bat & (arrays == 0.0) & (F > 1e-3)
    assert on_battery.any() and np.all(used[bat] <= 10_000.0 * (1 + 1e-9))
    assert np.all(soc[bat] >= BATTERY["soc_min"] - 1e-6)
    # … until the reserve: then in full shadow the thruster is off (the bus alone draws the battery)
    dark_off = (arrays == 0.0) & ~bat
    assert dark_off.any() and np.all(F[dark_off] < 1e-200)
    eb = p["energy_balance"]
    assert eb["battery_refits"] >= 1 and eb["soc_min_reached"] < BATTERY["soc_min"]   # the bus used the reserve
    assert abs(eb["balance_error_Wh"]) < 1e-9 * eb["stored_Wh"]
    assert eb["stored_Wh"] == pytest.approx(0.9 * eb["charge_drawn_Wh"], rel=1e-12)
    assert eb["delivered_Wh"] == pytest.approx(0.8 * eb["taken_Wh"], rel=1e-12)
    assert eb["unserved_Wh"] == 0.0 and r["feasibility"]["verdict"] == "feasible"
    # with the battery the thruster can run more than the lit fraction of the time
    assert r["feasibility"]["runnable_fraction"] > 1.0 - p["eclipse_fraction"] + 0.05


def _table_cp(isp_min_frac):
    cp = np.zeros(CP_SIZE)
    cp[C.CP_POWER_1AU], cp[C.CP_COUNT], cp[C.CP_THROTTLE], cp[C.CP_UMAX] = 80.0, 1.0, 1.0, 1e-6
    pw = {"operating_points": [(8.5, 0.39 / 2.5, isp_min_frac), (74.0, 1.0, 1.0)], "pointing": "sun-tracking"}
    return np.concatenate([cp, power_params(pw)])


def test_thrust_and_isp_follow_the_operating_point():
    cp = _table_cp(1500.0 / 2500.0)
    mid = 0.5 * (8.5 + 74.0)
    assert thrust_fraction_at_power(8.4, cp) == 0.0
    assert thrust_fraction_at_power(mid, cp) == pytest.approx(0.5 * (0.39 + 2.5) / 2.5)
    f_mid = 0.5 * (0.39 + 2.5) / 2.5
    p, isp = operating_point_at_thrust(f_mid, cp)
    assert p == pytest.approx(mid) and isp * 2500.0 == pytest.approx(2000.0)      # Isp linear in power
    p, isp = operating_point_at_thrust(0.5 * 0.39 / 2.5, cp)                       # below F_min: pulsed at P_min
    assert p == pytest.approx(0.5 * 8.5) and isp * 2500.0 == pytest.approx(1500.0)
    # ṁ = F/(g0 Isp): the mass variable grows by c_ref/c = 2500/2000 at the mid point
    assert mass_rate_factor(f_mid * 1e-6, 0.0, cp) == pytest.approx(2500.0 / 2000.0)


def test_mass_flow_follows_the_isp_of_the_operating_point():
    spec = load_preset("thruster-nasa-457m")
    spec["duration_days"] = 0.15
    spec["propulsion"].update(thruster="custom", custom={"thrust_max_N": 2.5, "thrust_min_N": 0.39, "isp_s": 2500,
                                                         "isp_min_s": 1500, "power_min_kW": 8.5, "power_max_kW": 74})
    spec["propulsion"]["power"] = {"array_power_1au_kW": 40.0}        # below 74 kW: the thruster works throttled
    r = run_job(spec)
    assert r["status"] == "succeeded", r["status"]
    p, d = r["power"], r["thrust_dense"]
    isp, F, t = np.asarray(p["isp_s"]), np.asarray(d["thrust_N"]), np.asarray(d["t_s"])
    assert p["isp_follows_power"] and 1500.0 <= isp.min() < isp.max() < 2500.0
    # effective Isp of the run = ∫F dt / (g0 Δm), against the impulse-weighted harmonic mean of the dense Isp
    g0 = 9.80665
    impulse = r["thrust_mean_N"] * r["summary"]["duration_days"] * 86400.0
    isp_eff = impulse / (g0 * r["propellant_kg"])
    isp_dense = np.trapezoid(F, t) / np.trapezoid(F / isp, t)
    assert isp_eff == pytest.approx(isp_dense, rel=0.03)
    assert isp_eff < 2500.0 * 0.97                                     # a fixed-Isp model would give 2500 s


def test_body_fixed_arrays_see_the_cosine_of_the_sun():
    """Dawn-dusk orbit, arrays facing the orbit normal: power ∝ sin β (no eclipse); facing the Sun: constant."""
    out = {}
    for pointing in ("sun-tracking", "body-fixed"):
        spec = load_preset("power-dawn-dusk-nasa-457m")
        spec["duration_days"] = 0.05
        spec["propulsion"]["power"] = {"array_power_1au_kW": 80.0, "pointing": pointing, "normal_rtn": [0, 0, 1]}
        out[pointing] = run_job(spec)
    st, bf = out["sun-tracking"], out["body-fixed"]
    tp = np.asarray(bf["power"]["t_s"])
    beta = np.interp(tp, bf["t_s"], bf["lighting"]["beta_deg"])
    ratio = np.asarray(bf["power"]["array_power_W"]) / np.interp(tp, st["power"]["t_s"], st["power"]["array_power_W"])
    np.testing.assert_allclose(ratio, np.sin(np.radians(beta)), atol=2e-3)   # the Sun seen from the Moon vs the craft
    spec = load_preset("power-dawn-dusk-nasa-457m")
    spec["propulsion"]["power"] = {"array_power_1au_kW": 80.0, "pointing": "body-fixed", "normal_rtn": [0, 0, 0]}
    with pytest.raises(SpecError) as e:
        parse_spec(spec)
    assert "normal_rtn" in e.value.errors[0]["loc"]


def test_battery_must_be_able_to_run_the_thruster():
    spec = load_preset("power-noon-midnight-battery-nasa-457m")
    spec["propulsion"]["power"]["battery"]["thruster_power_kW"] = 5.0       # below the 8.5 kW minimum
    with pytest.raises(SpecError) as e:
        parse_spec(spec)
    assert "thruster_power_kW = 5 kW" in e.value.errors[0]["msg"] and ">= 8.5 kW" in e.value.errors[0]["msg"]


def test_b_windows_in_shadow_are_moved_and_the_result_says_so():
    spec = load_preset("power-noon-midnight-nasa-457m")
    spec["duration_days"] = 0.07
    spec["controller"].update(mode="scheduled", terminal={"target": "plane"}, switch_latitude_deg=10.0)
    spec["controller"].pop("arc_s", None)
    r = run_job(spec)
    assert r["status"] == "succeeded", r["status"]
    moved = r["b_windows_moved"]
    assert moved and all(m["power_factor_mean"] < 0.05 for m in moved)
    in_shadow = [m for m in r["modes"] if "in shadow" in m["reason"]]
    assert [(m["t0_s"], m["mode"]) for m in in_shadow] == [(w["t0_s"], "A-node") for w in moved]
    # every B arc flown is lit: the available thrust inside it is not zero
    d = r["thrust_dense"]
    t, avail = np.asarray(d["t_s"]), np.asarray(d["thrust_available_N"])
    b_arcs = [m for m in r["modes"] if m["mode"] == "B"]
    assert b_arcs
    for m in b_arcs:
        sel = (t >= m["t0_s"]) & (t <= m["t1_s"])
        assert avail[sel].mean() > 0.5


def test_verdict_floor_accounts_for_the_duty_cycle_the_light_allows():
    """3500 kg: the NASA-457M's 2.5 N is above the 1.8 N floor, but not lit ≈ 60 % of the time."""
    spec = load_preset("power-noon-midnight-nasa-457m")
    spec["duration_days"] = 0.1
    spec["propulsion"].update(dry_mass_kg=3200.0, propellant_kg=300.0)
    f = run_job(spec)["feasibility"]
    assert f["thrust_available_N"] > f["thrust_floor_N"]
    assert f["thrust_floor_when_runnable_N"] == pytest.approx(f["thrust_floor_N"] / f["runnable_fraction"], rel=1e-12)
    assert f["thrust_floor_when_runnable_N"] > f["thrust_available_N"] and f["verdict"] == "infeasible"
    text = next(x["text"] for x in f["reasons"] if x["limit"] == "physics")
    assert "while it runs" in text and math.isclose(f["mass_feasible_max_kg"],
                                                    f["thrust_available_mean_N"] / f["thrust_floor_per_kg_N"])
