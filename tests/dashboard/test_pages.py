"""The dashboard's pages router (orbitdeck.api.routes.pages) and the frontend's self-containment."""

from __future__ import annotations

import re
from pathlib import Path

import plotly
import pytest
import viser
from fastapi import FastAPI
from fastapi.testclient import TestClient

from orbitdeck.api.routes.pages import FRONTEND_DIR, router

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def client():
    app = FastAPI()
    app.include_router(router)
    return TestClient(app)


def test_editor_and_shared_pages(client):
    page = client.get("/")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert 'id="spec-form"' in page.text and "/static/js/editor.js" in page.text
    shared = client.get("/s/some-token")
    assert shared.status_code == 200 and "/static/js/share.js" in shared.text and "fork-button" in shared.text


def test_vendor_files_come_from_the_installed_packages(client):
    js = client.get("/vendor/plotly.min.js")
    assert js.status_code == 200
    assert js.content == (Path(plotly.__file__).parent / "package_data" / "plotly.min.js").read_bytes()
    viewer = client.get("/vendor/viser/index.html")
    assert viewer.status_code == 200
    assert viewer.content == (Path(viser.__file__).parent / "client" / "build" / "index.html").read_bytes()
    assert client.get("/vendor/viser/", follow_redirects=False).status_code in (301, 302, 307)


def test_static_files_and_no_escape_from_the_frontend_folder(client):
    assert client.get("/static/js/editor.js").status_code == 200
    assert client.get("/static/css/app.css").status_code == 200
    assert client.get("/static/nope.js").status_code == 404
    for sneaky in ("/static/%2e%2e/backend/pyproject.toml", "/static/..%2fMakefile", "/vendor/viser/..%2f__init__.py"):
        assert client.get(sneaky).status_code == 404, sneaky


def test_every_asset_the_pages_name_is_served(client):
    for page in ("index.html", "share.html"):
        html = (FRONTEND_DIR / page).read_text()
        refs = re.findall(r'(?:src|href)="(/[^"#?]+)"', html)
        assert refs
        for ref in refs:
            assert client.get(ref).status_code == 200, f"{page} references {ref}"


def test_module_imports_resolve():
    for js in (FRONTEND_DIR / "js").glob("*.js"):
        for target in re.findall(r'from\s+"(\./[^"]+)"', js.read_text()):
            assert (js.parent / target).is_file(), f"{js.name} imports missing {target}"


def test_nothing_loads_from_the_internet():
    """No absolute http(s) URL in any page, script or style (the SVG namespace name is not a load)."""
    for path in FRONTEND_DIR.rglob("*"):
        if path.suffix in (".html", ".js", ".css"):
            text = path.read_text().replace("http://www.w3.org/2000/svg", "")
            assert not re.search(r"https?://", text), f"{path.relative_to(REPO)} names an external URL"
