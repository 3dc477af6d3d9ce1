"""The dashboard in Firefox (issue 6: "works in current Chromium and Firefox"): the editor loads,
a preset runs, the plots render with the expected traces and axis titles, no script errors.

Firefox is driven over WebDriver BiDi (tests/browser/firefox_bidi.py); skipped with the reason
when no Firefox is installed (.ci/run installs Debian's firefox-esr).
"""

from __future__ import annotations

import shutil
import socket
from pathlib import Path

import httpx
import pytest

from tests.browser.conftest import VIEWPORT
from tests.browser.helpers import canvas_is_drawn

FIREFOX = shutil.which("firefox-esr") or shutil.which("firefox")


@pytest.fixture(scope="module")
def firefox(server, tmp_path_factory):
    if not FIREFOX:
        pytest.skip("no Firefox installed (apt-get install firefox-esr; .ci/run does this)")
    from tests.browser.firefox_bidi import Firefox

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    ff = Firefox(FIREFOX, tmp_path_factory.mktemp("firefox-profile"), port)
    ff.set_viewport(VIEWPORT["width"], VIEWPORT["height"])
    yield ff
    ff.close()


def _set(ff, selector: str, value: str) -> None:
    ff.js(f"""(() => {{ const e = document.querySelector({selector!r}); e.value = {value!r};
              e.dispatchEvent(new Event('input', {{bubbles: true}})); e.dispatchEvent(new Event('change', {{bubbles: true}}));
              return true; }})()""")


def test_editor_runs_a_preset_and_plots_in_firefox(firefox, server, artifacts):
    ff = firefox
    ff.navigate(server + "/")
    ff.wait_for("document.body.dataset.ready === 'true'", timeout=60)
    n_presets = len(httpx.get(f"{server}/api/presets", timeout=30).json())
    assert ff.js("document.querySelectorAll('#preset-select option[value]:not([value=\"\"])').length") == n_presets
    _set(ff, "#preset-select", "thesis-table-3.1-20d-2x0")
    ff.wait_for("document.querySelector('#preset-meta').textContent.length > 0")
    _set(ff, 'input[name="duration_days"]', "1")
    ff.js("(() => { document.querySelector('#progress').dataset.status = ''; document.querySelector('#run-button').click(); return true; })()")
    status = ff.wait_for("['succeeded','failed','cancelled'].includes(document.querySelector('#progress').dataset.status) "
                         "&& document.querySelector('#progress').dataset.status", timeout=180)
    assert status == "succeeded"
    ff.wait_for("document.querySelector('#result-body') && document.querySelector('#result-body').dataset.rendered === 'true'",
                timeout=60)
    info = ff.js("""(() => { const p = document.getElementById('plot-elements'); const L = p._fullLayout;
                    return { n: p.data.filter(t => t.name !== 'shadow').length, len: p.data[0].x.length, y0: p.data[0].y[0],
                             titles: [1,2,3,4,5,6].map(k => L['yaxis' + (k > 1 ? k : '')].title.text) }; })()""")
    assert info["n"] == 6
    assert info["titles"] == ["a [km]", "e [–]", "i [deg]", "Ω [deg]", "ω [deg]", "ν [deg]"]
    assert info["len"] == 1 * 86400 // 600 + 1
    assert info["y0"] == pytest.approx(1837.4, abs=1e-6)
    png = ff.screenshot(artifacts / "50_firefox_results.png")
    colours, covered = canvas_is_drawn(png)
    assert colours > 50 and covered > 0.05
    assert ff.js("document.documentElement.scrollWidth <= window.innerWidth")  # readable at 1280x800: no sideways scroll
    assert not [e for e in ff.console_errors if "Software WebGL" not in e], ff.console_errors
