"""`amdesign view`: bad options fail on one line; the command serves on loopback and
stops on Ctrl-C (SIGINT) with exit 0."""

from __future__ import annotations

import selectors
import signal
import socket
import subprocess
import sys
import time
import urllib.request

from typer.testing import CliRunner

from amdesign.cli.app import app
from amdesign.report.live import LOOPBACK


def _run(*args: str):
    return CliRunner().invoke(app, ["view", *args])


def test_view_rejects_a_bad_port_and_samples():
    res = _run("--port", "70000")
    assert res.exit_code == 1 and "--port 70000" in res.output and "Traceback" not in res.output
    res = _run("--samples", "10")
    assert res.exit_code == 1 and "--samples" in res.output


def test_view_rejects_a_port_in_use():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((LOOPBACK, 0))
        s.listen()
        port = s.getsockname()[1]
        res = _run("--port", str(port))
    assert res.exit_code == 1 and f"--port {port}" in res.output and "cannot listen" in res.output


def test_view_serves_on_loopback_and_stops_on_ctrl_c():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((LOOPBACK, 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen(
        [sys.executable, "-c", "from amdesign.cli import main; main()", "view", "--port",
         str(port), "--samples", "1000"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    try:
        sel = selectors.DefaultSelector()
        sel.register(proc.stdout, selectors.EVENT_READ)
        out, deadline = "", time.monotonic() + 90
        while "Ctrl-C" not in out and time.monotonic() < deadline and proc.poll() is None:
            if sel.select(timeout=1.0):
                out += proc.stdout.readline()
        url = f"http://{LOOPBACK}:{port}"
        assert f"live viewer for m100-rrr at {url}" in out, out
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200 and "Viser" in page.read().decode()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_ctrl_c_while_the_viewer_is_announced_stops_it(monkeypatch):
    """A Ctrl-C that lands while the URL is printed (the server is up; the line can reach
    the terminal before the print returns) stops the server and exits 0, as one during the
    wait does. It exited 130 without stopping the server, seen once in a loaded suite
    (the test above, SIGINT sent as soon as the line was read)."""
    import amdesign.cli.view_cmd as view_cmd

    stopped = []

    class Viewer:  # the live viewer without its server
        url = f"http://{LOOPBACK}:1"

        def __init__(self, *args, **kwargs) -> None:
            pass

        def stop(self) -> None:
            stopped.append(True)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt("SIGINT")

    monkeypatch.setattr("amdesign.report.live.LiveViewer", Viewer)
    monkeypatch.setattr(view_cmd.console, "print", interrupted)
    res = _run("--samples", "1000")
    assert res.exit_code == 0 and stopped == [True], res.output
