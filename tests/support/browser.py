"""Headless Chromium for the tests of the interactive pages: load a page from its file, network off, run a script.

:func:`run_page` copies the page into the test's folder with two scripts added:
one first in ``<head>`` that records every error (uncaught exceptions, failed
loads of any resource, ``console.error``, unhandled promise rejections) and one
last in ``<body>`` that runs the test's JavaScript (an async function body that
fills the object ``out``) and writes ``out`` as JSON into the DOM.  Chromium
(the distribution's package, no downloaded browser) dumps the DOM with
``--dump-dom`` under a virtual time budget, with every network request sent to
a closed port and every host name unresolvable, and the JSON is read back.
"""
from __future__ import annotations

import html
import json
import os
import re
import shutil
import signal
import subprocess
from pathlib import Path

import pytest


def chromium() -> str | None:
    """The Chromium executable, or None."""
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return "/usr/bin/chromium" if os.access("/usr/bin/chromium", os.X_OK) else None


def require_chromium() -> str:
    path = chromium()
    if path is None:
        pytest.skip("headless Chromium is not installed (apt-get install chromium; .ci/run installs it)")
    return path


NETWORK_OFF = ("--proxy-server=http://127.0.0.1:9", "--host-resolver-rules=MAP * ~NOTFOUND",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               "--disable-quic", "--no-first-run", "--disable-default-apps", "--disable-extensions")

PRELUDE = """<script>
window.__errors = [];
window.addEventListener("error", function (e) {
  var t = e.target && e.target !== window ? " (" + (e.target.src || e.target.href || e.target.tagName) + ")" : "";
  window.__errors.push(String(e.message || "failed to load") + t);
}, true);
window.addEventListener("unhandledrejection", function (e) { window.__errors.push("unhandled rejection: " + e.reason); });
(function () { var ce = console.error; console.error = function () {
  window.__errors.push(Array.prototype.join.call(arguments, " ")); ce.apply(console, arguments); }; })();
</script>"""

RESULT_ID = "harness-result"


def run_page(page, script: str, folder, budget_ms: int = 30000, timeout_s: float = 180.0,
             window="1400,1800") -> dict:
    """Run ``script`` (the body of an async JS function filling ``out``) on ``page``; returns ``out``.

    ``out.errors`` holds every error the page raised, ``out.exception`` the
    script's own exception when it threw.
    """
    exe = require_chromium()
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    text = Path(page).read_text(encoding="utf-8")
    head = text.index("<head>") + len("<head>")
    tail = text.rindex("</body>")
    harness = ("<script>(async function () { const out = {}; try {\n" + script +
               "\n} catch (e) { out.exception = String((e && e.stack) || e); }\n"
               "await new Promise(r => setTimeout(r, 10)); out.errors = window.__errors;\n"
               f"const pre = document.createElement('pre'); pre.id = '{RESULT_ID}';\n"
               "pre.textContent = JSON.stringify(out); document.body.appendChild(pre); })();</script>")
    copy = folder / ("harness_" + Path(page).name)
    copy.write_text(text[:head] + PRELUDE + text[head:tail] + harness + text[tail:], encoding="utf-8")
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", f"--user-data-dir={folder / 'chromium-profile'}",
           *NETWORK_OFF, f"--window-size={window}", f"--virtual-time-budget={budget_ms}", "--dump-dom",
           copy.resolve().as_uri()]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise AssertionError(f"chromium did not finish within {timeout_s} s on {page}") from None
    finally:
        if proc.poll() is None:          # pragma: no cover - an interrupted test leaves no browser behind
            os.killpg(proc.pid, signal.SIGKILL)
        shutil.rmtree(folder / "chromium-profile", ignore_errors=True)
    m = re.search(f'<pre id="{RESULT_ID}">(.*?)</pre>', stdout, re.S)
    assert m, f"the page's test script wrote no result (chromium exit {proc.returncode}):\n{stderr[-3000:]}"
    return json.loads(html.unescape(m.group(1)))
