"""A minimal WebDriver BiDi client for Firefox (no geckodriver needed: Firefox speaks BiDi itself
with ``--remote-debugging-port``). Enough for the Firefox smoke test: navigate, evaluate
JavaScript, set the viewport, take a screenshot, collect console errors.

The profile routes every non-loopback request to a closed local port (a dead proxy) and turns
off Firefox's background services, so the browser talks to nothing but the test's server.
"""

from __future__ import annotations

import base64
import json
import subprocess
import time
from pathlib import Path

PREFS = {
    "network.proxy.type": 1,
    "network.proxy.http": "127.0.0.1", "network.proxy.http_port": 9,
    "network.proxy.ssl": "127.0.0.1", "network.proxy.ssl_port": 9,
    "network.proxy.no_proxies_on": "localhost, 127.0.0.1",
    "network.proxy.allow_hijacking_localhost": False,
    "app.update.enabled": False, "app.update.auto": False,
    "browser.shell.checkDefaultBrowser": False,
    "datareporting.healthreport.uploadEnabled": False, "datareporting.policy.dataSubmissionEnabled": False,
    "toolkit.telemetry.enabled": False, "toolkit.telemetry.unified": False,
    "browser.safebrowsing.malware.enabled": False, "browser.safebrowsing.phishing.enabled": False,
    "browser.safebrowsing.downloads.enabled": False, "extensions.update.enabled": False,
    "services.settings.server": "http://127.0.0.1:9/", "network.captive-portal-service.enabled": False,
    "network.connectivity-service.enabled": False, "browser.startup.homepage_override.mstone": "ignore",
    "remote.prefs.recommended": True,
}


class Firefox:
    def __init__(self, executable: str, profile: Path, port: int):
        profile.mkdir(parents=True, exist_ok=True)
        (profile / "user.js").write_text("".join(f"user_pref({json.dumps(k)}, {json.dumps(v)});\n" for k, v in PREFS.items()))
        self.proc = subprocess.Popen(
            [executable, "--headless", "--no-remote", "--profile", str(profile), "--remote-debugging-port", str(port)],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env={"HOME": str(profile), "PATH": "/usr/bin:/bin"},
        )
        deadline = time.monotonic() + 60
        for line in iter(self.proc.stderr.readline, b""):
            if b"WebDriver BiDi listening" in line or time.monotonic() > deadline:
                break
        from websockets.sync.client import connect

        self.ws = connect(f"ws://127.0.0.1:{port}/session", max_size=64 * 1024 * 1024, open_timeout=30)
        self._id = 0
        self.console_errors: list[str] = []
        self.command("session.new", {"capabilities": {}})
        self.command("session.subscribe", {"events": ["log.entryAdded"]})
        self.context = self.command("browsingContext.getTree", {})["contexts"][0]["context"]

    def command(self, method: str, params: dict, timeout: float = 120.0) -> dict:
        self._id += 1
        self.ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        deadline = time.monotonic() + timeout
        while True:
            msg = json.loads(self.ws.recv(timeout=max(0.1, deadline - time.monotonic())))
            if msg.get("method") == "log.entryAdded" and msg["params"].get("level") == "error":
                self.console_errors.append(msg["params"].get("text", ""))
            if msg.get("id") == self._id:
                if msg.get("type") == "error":
                    raise RuntimeError(f"{method}: {msg.get('error')}: {msg.get('message')}")
                return msg["result"]

    def navigate(self, url: str) -> None:
        self.command("browsingContext.navigate", {"context": self.context, "url": url, "wait": "complete"})

    def set_viewport(self, width: int, height: int) -> None:
        self.command("browsingContext.setViewport", {"context": self.context, "viewport": {"width": width, "height": height}})

    def js(self, expression: str):
        """Evaluate an expression (promises awaited) and return its JSON value."""
        r = self.command("script.evaluate", {"expression": f"JSON.stringify(({expression}))", "target": {"context": self.context},
                                             "awaitPromise": True})
        if r.get("type") == "exception":
            raise RuntimeError(r["exceptionDetails"].get("text"))
        value = r["result"].get("value")
        return None if value is None else json.loads(value)

    def wait_for(self, expression: str, timeout: float = 120.0, interval: float = 0.25):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = self.js(expression)
            if value:
                return value
            time.sleep(interval)
        raise TimeoutError(f"timed out waiting for {expression}")

    def screenshot(self, path: Path) -> bytes:
        png = base64.b64decode(self.command("browsingContext.captureScreenshot", {"context": self.context})["data"])
        path.write_bytes(png)
        return png

    def close(self) -> None:
        try:
            self.command("session.end", {}, timeout=10)
        except Exception:  # noqa: BLE001 - the browser may already be gone
            pass
        self.ws.close()
        self.proc.terminate()
        try:
            self.proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
