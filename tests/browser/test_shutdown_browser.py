"""Ctrl-C of a server whose pages are sweeping: background work stops at once, the process ends
cleanly and leaves no half-written cache entry."""

from __future__ import annotations

import signal
import time

import pytest

from helpers import AppServer, wait_for_page

pytestmark = pytest.mark.browser


def test_ctrl_c_stops_the_sweeps_at_once(browser, tmp_path):
    """Three pages sweep 100 points × 8 windows × 19 surrogates (minutes of work). Before the
    background stopped on exit, the server computed every queued point first: 75 s."""
    srv = AppServer(tmp_path / "cache").start()
    pages = []
    try:
        for ric in (10, 11, 12):
            page = browser.new_context().new_page()
            page.goto(f"{srv.url}?windows=8&surrogates=19&ric_um={ric}")
            pages.append(page)
        for page in pages:
            wait_for_page(page)
        time.sleep(4)                    # the sweeps run (their pages are up)
        srv.proc.send_signal(signal.SIGINT)
        srv.proc.wait(timeout=30)        # a hang fails here, not the suite's timeout
        assert srv.proc.returncode == 0
        assert "Traceback" not in srv.log(), srv.log()[-3000:]
        assert not list((tmp_path / "cache").rglob("*.tmp"))
    finally:
        if srv.proc is not None and srv.proc.poll() is None:
            srv.stop()
        for page in pages:
            page.context.close()
