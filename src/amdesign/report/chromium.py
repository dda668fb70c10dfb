"""Headless Chromium driven over the DevTools pipe: open a page, wait for it, capture it.

Talks the DevTools protocol over ``--remote-debugging-pipe`` (file descriptors 3 and
4, NUL-separated JSON), so no WebSocket client or browser driver is needed. WebGL runs
on SwiftShader (software), so 3-D views render on a machine without a GPU. Used by
``amdesign report --pdf`` (:func:`print_pdf`) and by the browser tests.
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from amdesign.errors import AmdesignError

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")
"""Names a Chromium binary goes by on PATH, tried in this order."""

FLAGS = [  # no --allow-file-access-from-files: pages load as in a user's browser
    "--headless",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--remote-debugging-pipe",
]


def find_chromium() -> str | None:
    """Path of a Chromium binary, or None."""
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


_TRAMPOLINE = (
    "import os, sys; r, w = int(sys.argv[1]), int(sys.argv[2]); os.dup2(r, 3); os.dup2(w, 4); "
    "os.close(r); os.close(w); os.execv(sys.argv[3], sys.argv[3:])"
)
"""Run in the child: fds (argv 1, 2) -> 3, 4, then exec Chromium (argv 3...)."""


def _above_nine(fd: int) -> int:
    """``fd`` moved to a descriptor number of 10 or more (close-on-exec); ``fd`` closed."""
    high = fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10)
    os.close(fd)
    return high


class _Pipe:
    def __init__(self, write_fd: int, read_fd: int) -> None:
        self.w = os.fdopen(write_fd, "wb", buffering=0)
        self.r = os.fdopen(read_fd, "rb", buffering=0)
        self.buf = b""
        self.next_id = 0
        self.events: list[dict] = []

    def close(self) -> None:
        """Close both ends (idempotent)."""
        self.w.close()
        self.r.close()

    def send(self, method: str, params: dict | None = None, session: str | None = None) -> int:
        self.next_id += 1
        msg: dict = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        self.w.write(json.dumps(msg).encode() + b"\0")
        return self.next_id

    def recv(self) -> dict:
        while b"\0" not in self.buf:
            chunk = self.r.read(1 << 20)
            if not chunk:
                raise RuntimeError("chromium closed the DevTools pipe")
            self.buf += chunk
        raw, self.buf = self.buf.split(b"\0", 1)
        return json.loads(raw)

    def call(self, method: str, params: dict | None = None, session: str | None = None) -> dict:
        mid = self.send(method, params, session)
        while True:
            msg = self.recv()
            if msg.get("id") == mid:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)


class Browser:
    """One headless Chromium with one page attached, driven over the DevTools pipe.

    Use as a context manager; :meth:`open` navigates, :meth:`evaluate` runs JavaScript,
    :meth:`screenshot` and :meth:`pdf` capture the page.
    """

    def __init__(self, chromium: str, window: tuple[int, int] = (1200, 900)) -> None:
        self.proc: subprocess.Popen | None = None
        self.pipe: _Pipe | None = None
        self.profile = tempfile.mkdtemp(prefix="amdesign-chromium-")
        try:
            self._start(chromium, window)
        except BaseException:
            self.close()  # a browser that failed to start leaves no process and no profile
            raise

    def _start(self, chromium: str, window: tuple[int, int]) -> None:
        """Start Chromium on the DevTools pipe and attach one page."""
        to_chrome_r, to_chrome_w = os.pipe()
        from_chrome_r, from_chrome_w = os.pipe()
        self.pipe = _Pipe(to_chrome_w, from_chrome_r)  # the parent's ends, closed by close()
        # Chromium reads fd 3 and writes fd 4. A small Python trampoline moves the child's
        # ends there and execs Chromium (no preexec_fn, which is unsafe in a threaded
        # parent); they are first moved above 9 so that the moves cannot clobber each other.
        child_r, child_w = _above_nine(to_chrome_r), _above_nine(from_chrome_w)
        try:
            self.proc = subprocess.Popen(
                [sys.executable, "-c", _TRAMPOLINE, str(child_r), str(child_w), chromium, *FLAGS,
                 *(["--no-sandbox"] if os.geteuid() == 0 else []),
                 f"--window-size={window[0]},{window[1]}",
                 f"--user-data-dir={self.profile}", "about:blank"],
                pass_fds=(child_r, child_w),
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            )
        finally:
            os.close(child_r)
            os.close(child_w)
        target = self.pipe.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.pipe.call("Target.attachToTarget",
                                      {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            self.call(f"{domain}.enable")

    def call(self, method: str, params: dict | None = None) -> dict:
        return self.pipe.call(method, params, self.session)

    def open(self, url: str, timeout_s: float = 30.0) -> bool:
        """Navigate to ``url``; True when the load event fired within ``timeout_s``."""
        self.call("Page.navigate", {"url": url})
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            msg = self.pipe.recv()
            self.pipe.events.append(msg)
            if msg.get("method") == "Page.loadEventFired":
                return True
        return False

    def evaluate(self, expression: str):
        """The JSON value of a JavaScript expression (promises awaited)."""
        res = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                             "awaitPromise": True})
        if "exceptionDetails" in res:
            raise RuntimeError(f"{expression}: {res['exceptionDetails'].get('text')}")
        return res["result"].get("value")

    def wait_for(self, expression: str, timeout_s: float = 20.0):
        """Poll ``expression`` until it is truthy; its last value (falsy on time-out)."""
        deadline = time.monotonic() + timeout_s
        value = self.evaluate(expression)
        while not value and time.monotonic() < deadline:
            time.sleep(0.2)
            value = self.evaluate(expression)
        return value

    def screenshot(self, selector: str | None = None) -> bytes:
        """PNG of the viewport, or of the element ``selector`` (scrolled into view)."""
        params: dict = {"format": "png"}
        if selector is not None:
            rect = self.evaluate(
                f"(() => {{ const e = document.querySelector({json.dumps(selector)});"
                " e.scrollIntoView(); const r = e.getBoundingClientRect();"
                " return {x: r.left + window.scrollX, y: r.top + window.scrollY,"
                " width: r.width, height: r.height}; })()")
            params["clip"] = {**rect, "scale": 1}
            params["captureBeyondViewport"] = True
        return base64.b64decode(self.call("Page.captureScreenshot", params)["data"])

    def pdf(self) -> bytes:
        """The page printed to PDF (A4, backgrounds)."""
        res = self.call("Page.printToPDF", {"printBackground": True, "paperWidth": 8.27,
                                            "paperHeight": 11.69})
        return base64.b64decode(res["data"])

    def errors(self) -> list[str]:
        """Console errors, uncaught exceptions and error log entries so far."""
        out = []
        for ev in self.pipe.events:
            method = ev.get("method")
            p = ev.get("params", {})
            if method == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                out.append(d.get("exception", {}).get("description") or d.get("text", "exception"))
            elif method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append(" ".join(str(a.get("value", "")) for a in p.get("args", [])))
            elif method == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                out.append(p["entry"].get("text", "log error"))
        return out

    def close(self) -> None:
        """Ask Chromium to close, wait for it (killed after 10 s), close the pipe and remove
        the profile; safe on a browser that never started."""
        if self.pipe is not None and self.proc is not None:
            try:
                self.pipe.send("Browser.close")
            except OSError:
                pass
        if self.proc is not None:
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        if self.pipe is not None:
            self.pipe.close()
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def require_chromium(option: str = "--pdf") -> str:
    """The Chromium binary, or AmdesignError saying how to get one."""
    path = find_chromium()
    if path is None:
        raise AmdesignError(f"{option} needs Chromium ({', '.join(CHROMIUM_NAMES)} on PATH); "
                            "install it (Debian: apt-get install chromium) or leave "
                            f"{option} out")
    return path


VIEWER_READY = ("!document.querySelector('[data-amdesign-viewer]') || "
                "(window.amdesignViewerState && (window.amdesignViewerState.loaded || "
                "window.amdesignViewerState.error))")
"""True once the page's 3-D view (if it has one) has drawn or failed."""


def print_pdf(page: Path, chromium: str, timeout_s: float = 60.0) -> bytes:
    """``page`` (an HTML file) printed to PDF by headless Chromium, after its images and
    3-D view have loaded. Raises AmdesignError when Chromium fails."""
    try:
        with Browser(chromium) as browser:
            if not browser.open(Path(page).resolve().as_uri(), timeout_s):
                raise AmdesignError(f"Chromium did not finish loading {page} within "
                                    f"{timeout_s:g} s")
            browser.wait_for(VIEWER_READY, timeout_s)
            return browser.pdf()
    except (OSError, RuntimeError) as err:
        raise AmdesignError(f"Chromium could not print {page} to PDF: {err}") from None
