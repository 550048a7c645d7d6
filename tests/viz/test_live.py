"""`twin run --viz` serves Meshcat on loopback only, and a run with it ends like any other."""

from __future__ import annotations

import json
import re
import subprocess
import sys

from tests.helpers import REPO


def listening(port: int) -> list[str]:
    """The local addresses of the sockets listening on `port` (IPv4 and IPv6, as /proc/net shows them)."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in open(table).read().splitlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            address, hex_port = local.rsplit(":", 1)
            if state == "0A" and int(hex_port, 16) == port:  # 0A: LISTEN
                found.append(address)
    return found


def test_viz_binds_loopback_and_the_run_ends_with_its_summary(tmp_path, user_fmu):
    summary = tmp_path / "summary.json"
    twin = subprocess.Popen([sys.executable, "-m", "twin_cli", "run", "reaching", "--viz", "--realtime", "--speed",
                             "4", "--steps", "400", "--summary-json", str(summary)], cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = ""
        while "Meshcat live view" not in line:
            line = twin.stderr.readline()
            assert line, "no live view URL"
        port = int(re.search(r"127\.0\.0\.1:(\d+)/static/", line).group(1))
        addresses = listening(port)
        out, err = twin.communicate(timeout=60)
    finally:
        twin.kill()
    assert addresses and all(a in ("0100007F", "00000000000000000000000001000000") for a in addresses), addresses
    assert twin.returncode == 0, err
    assert "Traceback" not in err and "trajectory sha256" in out
    assert json.loads(summary.read_text())["status"] == "completed"
