"""Kill a command and see which of its helper processes are left (tests of the worker pools)."""
from __future__ import annotations

import os
import subprocess
import time


def children_then_kill(cmd, sig, n_children=2, timeout_s=60.0, cwd=None):
    """Start ``cmd``, wait for ``n_children`` processes under it, send ``sig``; return those alive 5 s later.

    Whatever happens, every process started here is killed before returning (no test leaves one behind).
    """
    import psutil
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=cwd)
    kids = []
    try:
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout_s and proc.poll() is None:
            kids = psutil.Process(proc.pid).children(recursive=True)
            if len(kids) >= n_children:
                break
            time.sleep(0.02)
        assert len(kids) >= n_children, "the helper processes never started"
        os.kill(proc.pid, sig)
        proc.wait(timeout=30)
        deadline, alive = time.monotonic() + 5.0, kids
        while time.monotonic() < deadline and alive:
            alive = [k for k in kids if k.is_running() and k.status() != psutil.STATUS_ZOMBIE]
            time.sleep(0.05)
        return alive
    finally:
        for k in kids:
            try:
                k.kill()
            except psutil.NoSuchProcess:
                pass
        if proc.poll() is None:
            proc.kill()
            proc.wait()
