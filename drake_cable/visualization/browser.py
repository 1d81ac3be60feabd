"""Headless Chromium on the HTML scenes: screenshots and the page's probe (what the viewer drew),
for the browser tests and the docs gallery. Nothing here runs during a simulation.

The browser runs with a fresh profile in a temporary folder, no sandbox (root in CI), no GPU
(the viewer draws on a 2-D canvas) and every background service off; the pages themselves
forbid network requests (their Content-Security-Policy), so nothing leaves the machine. Chromium's
``--virtual-time-budget`` lets the page run (and play back) for that many milliseconds of virtual
time before the screenshot or the DOM dump, independent of the machine's speed.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

#: Executable names tried in order (``DRAKE_CABLE_BROWSER`` overrides them with a path).
BROWSER_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
BROWSER_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-default-apps",
    "--disable-extensions",
    "--hide-scrollbars",
    "--force-device-scale-factor=1",
)
_PROBE = re.compile(r'<pre id="probe"[^>]*>(.*?)</pre>', re.S)


class BrowserError(RuntimeError):
    """Chromium is missing, failed or timed out."""


def find_browser() -> str | None:
    """Path of a Chromium executable, or None."""
    override = os.environ.get("DRAKE_CABLE_BROWSER")
    if override:
        return override if Path(override).is_file() else shutil.which(override)
    for name in BROWSER_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def _run(args: list[str], timeout: float) -> subprocess.CompletedProcess:
    browser = find_browser()
    if browser is None:
        raise BrowserError(f"no Chromium found (tried {', '.join(BROWSER_NAMES)}; set DRAKE_CABLE_BROWSER)")
    with tempfile.TemporaryDirectory(prefix="drake_cable_chromium_") as profile:
        cmd = [browser, *BROWSER_FLAGS, f"--user-data-dir={profile}", *args]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)
        except subprocess.TimeoutExpired as exc:
            raise BrowserError(f"chromium timed out after {timeout:g} s: {' '.join(cmd)}") from exc
    if done.returncode != 0:
        raise BrowserError(f"chromium exited with {done.returncode}: {done.stderr[-2000:]}")
    return done


def page_url(path: str | Path, fragment: str = "") -> str:
    """file:// URL of a page, with ``#fragment`` viewer options (e.g. ``t=2&play=0``)."""
    url = Path(path).resolve().as_uri()
    return f"{url}#{fragment}" if fragment else url


def screenshot(
    page: str | Path,
    png: str | Path,
    *,
    fragment: str = "",
    size: tuple[int, int] = (1200, 800),
    budget_ms: int = 3000,
    timeout: float = 180.0,
) -> Path:
    """Screenshot of ``page`` (an HTML file) after ``budget_ms`` of virtual time, as PNG."""
    png = Path(png).resolve()
    _run(
        [
            f"--window-size={size[0]},{size[1]}",
            f"--screenshot={png}",
            f"--virtual-time-budget={budget_ms}",
            page_url(page, fragment),
        ],
        timeout,
    )
    if not png.is_file():
        raise BrowserError(f"chromium wrote no screenshot {png}")
    return png


def probe(
    page: str | Path,
    *,
    fragment: str = "",
    size: tuple[int, int] = (1200, 800),
    budget_ms: int = 3000,
    timeout: float = 180.0,
) -> dict:
    """The viewer's probe after ``budget_ms`` of virtual time: a dict with ``frame``, ``t``,
    ``drawn`` (items drawn per layer id), ``op_px`` (operational point on screen) and more
    (see viewer.js)."""
    done = _run(
        [
            f"--window-size={size[0]},{size[1]}",
            f"--virtual-time-budget={budget_ms}",
            "--dump-dom",
            page_url(page, fragment),
        ],
        timeout,
    )
    match = _PROBE.search(done.stdout)
    if match is None or not match.group(1).strip():
        raise BrowserError("the page wrote no probe (did its script run?)")
    return json.loads(html.unescape(match.group(1)))
