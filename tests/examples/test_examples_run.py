"""Every numbered example in examples/ runs in its short form against a real service (exit code 0,
its plot written as self-contained HTML), and the figures it prints equal the server's result."""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((REPO / "examples").glob("[0-9][0-9]_*.py"))
LINE = re.compile(r"^(?P<label>[^:]+): (?P<value>-?\d[\d.]*(?:e[+-]?\d+)?) (?P<unit>\S.*)$")
BARE_NUMBER = re.compile(r"\d\s*$")


def test_examples_are_numbered():
    names = [p.name for p in EXAMPLES]
    assert names[:7] == [
        "01_propagate_thesis_orbit.py", "02_degree_study.py", "03_controller_a_node_only.py",
        "04_50_day_sun_synchronous.py", "05_formation_budgets.py", "06_sweep_w3.py", "07_thruster_feasibility.py",
    ], names


_runs: dict[str, tuple[dict, str, Path]] = {}


def run_example(server, name: str, tmp_path_factory) -> tuple[dict[str, tuple[float, str]], str, Path]:
    """Run examples/NAME once per session; returns ({label: (value, unit)}, stdout, out folder)."""
    if name in _runs:
        return _runs[name]
    out = tmp_path_factory.mktemp(name.removesuffix(".py"))
    env = {
        **os.environ,
        "PATH": "/usr/bin:/bin",
        "PYTHONPATH": os.pathsep.join([str(REPO / "backend"), os.environ.get("PYTHONPATH", "")]),
    }
    env.pop("ORBITDECK_API_TOKEN", None)
    proc = subprocess.run(
        [sys.executable, str(REPO / "examples" / name), "--url", server.url, "--out", str(out)],
        capture_output=True, text=True, timeout=120, env=env, cwd=out,
    )
    assert proc.returncode == 0, f"{name} exited {proc.returncode}\nstdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
    figures: dict[str, tuple[float, str]] = {}
    for line in proc.stdout.splitlines():
        # every printed number carries a unit: no line may end in a bare number (a link's random token may end in a digit)
        assert not BARE_NUMBER.search(re.sub(r"https?://\S+$", "", line)), f"{name}: number without a unit: {line!r}"
        m = LINE.match(line)
        if m:
            figures[m["label"].strip()] = (float(m["value"]), m["unit"])
    _runs[name] = (figures, proc.stdout, out)
    return _runs[name]


def close(printed: float, exact: float) -> bool:
    """Printed with %.6g (or %.4g): equal to that precision."""
    return math.isclose(printed, exact, rel_tol=2e-4, abs_tol=1e-12)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_runs_and_plots(examples_server, tmp_path_factory, path):
    figures, stdout, out = run_example(examples_server, path.name, tmp_path_factory)
    plot = out / (path.stem + ".html")
    assert plot.is_file(), f"{path.name} wrote no plot; stdout:\n{stdout}"
    html = plot.read_text()
    assert "Plotly.newPlot" in html
    assert '<script src="http' not in html  # plotly.js inlined: the page opens offline
    assert f"plot: {plot.name}" in stdout or str(plot) in stdout
    assert figures, f"{path.name} printed no figures with units"


def test_01_prints_the_servers_elements(examples_server, tmp_path_factory, od):
    figures, stdout, out = run_example(examples_server, "01_propagate_thesis_orbit.py", tmp_path_factory)
    result = od.run(od.preset("thesis-table-3.1-20d-25x25"), {"duration_days": 20.0}, max_points=2000)
    s = result["summary"]
    assert figures["duration"] == (20.0, "days")
    assert close(figures["periapsis altitude min"][0], s["periapsis_alt_min_km"])
    assert figures["periapsis altitude min"][1] == "km"
    assert close(figures["a end"][0], result["elements"]["a_km"][-1])
    assert close(figures["i end"][0], result["elements"]["i_deg"][-1]) and figures["i end"][1] == "deg"
    assert close(figures["e end"][0], result["elements"]["e"][-1])
    assert figures["a start"] == (1837.4, "km")
    oem = (out / "thesis_orbit.oem").read_text()
    assert oem.startswith("CCSDS_OEM_VERS = 2.0")
    assert re.search(r"share link: http://127\.0\.0\.1:\d+/s/\S{20,}", stdout)


def test_02_degree_study(examples_server, tmp_path_factory, od):
    figures, _, _ = run_example(examples_server, "02_degree_study.py", tmp_path_factory)
    result = od.run(od.preset("thesis-table-3.1-20d-25x25"),
                    {"duration_days": 2.0, "gravity.degree": 50, "gravity.order": 50}, max_points=2)
    assert close(figures["50x50 periapsis altitude min"][0], result["summary"]["periapsis_alt_min_km"])
    # the truncation error shrinks with the degree
    d = [figures[f"{n} max |h_p - h_p(50x50)|"][0] for n in ("10x10", "20x20", "25x25")]
    assert d[0] > d[1] > d[2] > 0


def test_03_controller_a(examples_server, tmp_path_factory, od):
    figures, _, _ = run_example(examples_server, "03_controller_a_node_only.py", tmp_path_factory)
    s = od.run(od.preset("thesis-table-5.1-node-only"), max_points=2)["summary"]
    assert figures["delta-v"] == (pytest.approx(s["dv_ms"], rel=2e-4), "m/s")
    assert close(figures["thrust max"][0], s["thrust_max_N"]) and figures["thrust max"][1] == "N"
    assert close(figures["node error max"][0], s["node_error_max_deg"])


def test_04_short_50_day(examples_server, tmp_path_factory, od):
    figures, stdout, _ = run_example(examples_server, "04_50_day_sun_synchronous.py", tmp_path_factory)
    r = od.run(od.preset("thesis-fig-5.22-50-day"), {"duration_days": 0.5}, max_points=2)
    assert figures["duration"] == (0.5, "days")
    assert close(figures["delta-v"][0], r["summary"]["dv_ms"])
    assert close(figures["propellant per year"][0], r["feasibility"]["propellant_per_year_kg"])
    assert close(figures["thrust floor"][0], r["feasibility"]["thrust_floor_N"])
    assert f"verdict:\n  {r['feasibility']['verdict']}" in stdout


def test_05_formation(examples_server, tmp_path_factory, od):
    figures, stdout, out = run_example(examples_server, "05_formation_budgets.py", tmp_path_factory)
    r = od.run(od.preset("paper-static-x-1km"), max_points=2)
    assert close(figures["paper-static-x-1km delta-v total"][0], r["dv_ms"]["total"])
    assert 490 < figures["paper-static-x-1km delta-v total"][0] < 515  # the paper's ≈ 503 m/s per year
    assert close(figures["paper-static-x-1km propellant"][0], r["propellant_kg"])
    assert "OEM refused with HTTP 409:" in stdout
    assert (out / "formation_static_x.csv").read_text().startswith("t_s,")


def test_06_sweep(examples_server, tmp_path_factory, od):
    figures, stdout, _ = run_example(examples_server, "06_sweep_w3.py", tmp_path_factory)
    assert "sweep: 5 child jobs, status succeeded" in stdout
    s = od.run(od.preset("thesis-fig-5.4-node-w3-1"), {"controller.weights.w3": 7}, max_points=2)["summary"]
    assert close(figures["w3=7 delta-v"][0], s["dv_ms"])
    dv = [figures[f"w3={w} delta-v"][0] for w in (1, 3, 7, 12, 20)]
    assert dv == sorted(dv, reverse=True)  # heavier thrust weight, less Δv


def test_07_thrusters(examples_server, tmp_path_factory, od):
    figures, stdout, _ = run_example(examples_server, "07_thruster_feasibility.py", tmp_path_factory)
    f = od.run(od.preset("thruster-nstar-dawn"), {"duration_days": 0.2}, max_points=2)["feasibility"]
    assert f"thruster-nstar-dawn verdict: {f['verdict']}" in stdout
    assert close(figures["thruster-nstar-dawn thrust floor"][0], f["thrust_floor_N"])
    assert close(figures["thruster-nstar-dawn propellant per year"][0], f["propellant_per_year_kg"])
    assert figures["thruster-nasa-457m thrust floor"] == (pytest.approx(0.5109, abs=1e-3), "N")  # README: 0.511 N
    assert "thruster-nasa-457m verdict: feasible" in stdout


def test_08_trade_map(examples_server, tmp_path_factory, od):
    if not (REPO / "examples" / "08_trade_map.py").exists():
        pytest.skip("no 08_trade_map.py")
    figures, stdout, _ = run_example(examples_server, "08_trade_map.py", tmp_path_factory)
    assert "sweep: 12 child jobs, status succeeded" in stdout
    f = od.run(od.preset("thruster-nasa-457m"), {"duration_days": 0.1, "propulsion.propellant_kg": 300.0},
               max_points=2)["feasibility"]
    assert close(figures["NASA-457M tank 300 kg propellant per year"][0], f["propellant_per_year_kg"])
    assert close(figures["NASA-457M tank 300 kg tank life"][0], f["years_of_propellant"])
