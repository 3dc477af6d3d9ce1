"""The thesis-dynamics report (quick version) runs end to end and states the thesis' numbers beside ours."""

import json

from orbitdeck.reports import generate_report


def test_quick_report_has_side_by_side_tables(tmp_path):
    md = generate_report("thesis-dynamics", tmp_path, quick=True)
    text = md.read_text()
    assert "≈ 70 over 105 days" in text  # the thesis' number
    for fig in ("3.5", "3.6", "3.7", "3.8", "3.9"):
        assert f"(Fig {fig})" in text
    data = json.loads((tmp_path / "thesis-dynamics.json").read_text())
    assert len(data["degree_study"]) == 5
    assert data["periapsis_drop_to_min_km"] > 0  # the periapsis decays (even over the quick 10 days)
    html = (tmp_path / "thesis-dynamics.html").read_text()
    assert "Plotly.newPlot" in html and "cdn" not in html.lower()[:2000]
