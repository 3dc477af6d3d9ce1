"""Browser tests: Playwright drives Debian's Chromium (/usr/bin/chromium, installed by .ci/run)
against the real service, started here as a uvicorn subprocess on a free loopback port with its
own database and results folder. Screenshots of every step go to tests/artifacts/ (git-ignored).

Marked ``browser``; skipped with a reason when Chromium or the playwright package is missing.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

REPO = Path(__file__).resolve().parents[2]
ARTIFACTS = REPO / "tests" / "artifacts"
CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync",
]
VIEWPORT = {"width": 1280, "height": 800}


def pytest_configure(config):
    config.addinivalue_line("markers", "browser: drives Chromium against a live service (tests/browser)")


def pytest_collection_modifyitems(items):
    for item in items:
        if "tests/browser/" in str(item.fspath).replace(os.sep, "/"):
            item.add_marker(pytest.mark.browser)


def _skip_reason() -> str | None:
    if not CHROMIUM.exists():
        return f"{CHROMIUM} not installed (apt-get install chromium; .ci/run does this)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "the playwright package is not installed (pip install -e 'backend[test]')"
    return None


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def server(tmp_path_factory):
    """Base URL of a running OrbitDeck service (the real app, real workers)."""
    reason = _skip_reason()
    if reason:
        pytest.skip(reason)
    root = tmp_path_factory.mktemp("orbitdeck-browser")
    port = _free_port()
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(REPO / "backend"), os.environ.get("PYTHONPATH", "")]),
        "DATABASE_URL": f"sqlite:///{root / 'orbitdeck.sqlite3'}",
        "ORBITDECK_RESULTS_DIR": str(root / "results"),
        "ORBITDECK_WORKERS": "2",
    }
    log = open(root / "server.log", "wb")
    proc = subprocess.Popen(
        [sys.executable, "-m", "uvicorn", "orbitdeck.api.app:create_app", "--factory", "--host", "127.0.0.1", "--port", str(port)],
        cwd=REPO, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
    )
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 90
    while True:
        if proc.poll() is not None:
            pytest.fail(f"the service exited with {proc.returncode}:\n{(root / 'server.log').read_text()[-3000:]}")
        try:
            if httpx.get(f"{url}/api/health", timeout=2).status_code == 200:
                break
        except httpx.HTTPError:
            pass
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail("the service did not answer /api/health within 90 s")
        time.sleep(0.3)
    yield url
    os.killpg(proc.pid, signal.SIGTERM)
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    log.close()
    shutil.copy(root / "server.log", ARTIFACTS / "server.log") if ARTIFACTS.exists() else None


@pytest.fixture(scope="session")
def browser(server):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        yield b
        b.close()


class Recorder:
    """Collects page errors so a test can assert the page ran clean, and saves numbered screenshots."""

    def __init__(self, page, artifacts: Path):
        self.page, self.artifacts, self.errors = page, artifacts, []
        page.on("pageerror", lambda e: self.errors.append(str(e)))

    def shot(self, name: str, **kw) -> Path:
        path = self.artifacts / f"{name}.png"
        self.page.screenshot(path=str(path), **kw)
        return path


@pytest.fixture(scope="module")
def editor(browser, server, artifacts):
    """One editor page for a module's tests, which build on each other in file order."""
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    page.set_default_timeout(30_000)
    rec = Recorder(page, artifacts)
    page.goto(server + "/")
    page.wait_for_selector("body[data-ready=true]", state="attached", timeout=90_000)  # the page loads slowly on a busy 2-core machine
    yield rec
    context.close()


def write_timings(artifacts: Path, entry: dict) -> None:
    path = artifacts / "timings.json"
    data = json.loads(path.read_text()) if path.exists() else {}
    data.update(entry)
    path.write_text(json.dumps(data, indent=2))
