"""Closed doors: every Meshcat that run, compare and inspect start listens on loopback only,
and static replays leave no server behind.

The listening sockets of this process are read from /proc/net/tcp and tcp6 (state 0A,
LISTEN), kept if their inode is one of this process's open file descriptors.
"""

from __future__ import annotations

import base64
import ipaddress
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import nsimp_drake.cli.run as cli_run
from nsimp_drake.cli import main
from nsimp_drake.experiments.scenario import load_scenario, shorten
from nsimp_drake.experiments.simulation import simulate
from nsimp_drake.viz.inspect import run_inspect
from nsimp_drake.viz.meshcat_host import LOCALHOST, make_meshcat
from nsimp_drake.viz.replay import write_recording_html

REPO = Path(__file__).resolve().parents[1]
DIAGRAMS = REPO / "diagrams"
PACKAGE = REPO / "nsimp_drake"


def listening_sockets() -> set[tuple[str, int]]:
    """(address, port) of every TCP socket this process listens on."""
    inodes = set()
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for row in Path(table).read_text().splitlines()[1:]:
            fields = row.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state == "0A" and inode in inodes:
                address, port = local.split(":")
                raw = bytes.fromhex(address)
                # /proc prints the address as 32-bit words in host (little-endian) order.
                raw = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
                found.add((str(ipaddress.ip_address(raw)), int(port, 16)))
    return found


def assert_loopback_only(sockets: set[tuple[str, int]]) -> None:
    assert sockets, "no listening socket found: the check would pass vacuously"
    for address, port in sockets:
        assert ipaddress.ip_address(address).is_loopback, f"listening on {address}:{port}"


def test_the_socket_reader_sees_a_server_on_every_interface():
    """The check can fail: pydrake's default Meshcat listens on all interfaces."""
    from pydrake.geometry import Meshcat

    before = listening_sockets()
    meshcat = Meshcat()  # the default this package never uses
    opened = listening_sockets() - before
    assert (any(not ipaddress.ip_address(a).is_loopback for a, _ in opened)
            and any(port == meshcat.port() for _, port in opened))
    del meshcat


@pytest.fixture
def sockets_at_replay(monkeypatch) -> list[set[tuple[str, int]]]:
    """The listening sockets right after each replay the command line writes."""
    seen = []

    def replay_and_look(*args, **kwargs):
        path = write_recording_html(*args, **kwargs)
        seen.append(listening_sockets())
        return path

    monkeypatch.setattr(cli_run, "write_recording_html", replay_and_look)
    return seen


def test_run_serves_its_replay_on_loopback_and_leaves_no_server(tmp_path, sockets_at_replay):
    seen = sockets_at_replay
    before = listening_sockets()
    assert main(["run", str(DIAGRAMS / "collision.yaml"), "--out", str(tmp_path / "out"),
                 "--duration", "0.2"]) == 0
    assert (tmp_path / "out" / "recording.html").stat().st_size > 100_000
    assert len(seen) == 1
    assert_loopback_only(seen[0] - before)
    assert listening_sockets() == before, "the replay's server is still running"


@pytest.mark.filterwarnings("ignore:.*:UserWarning")  # plots of 0.2 s runs with no collision
def test_compare_serves_its_replays_on_loopback(tmp_path, sockets_at_replay):
    seen = sockets_at_replay
    comparison = tmp_path / "comparison.yaml"
    comparison.write_text(f"name: loopback\ntracking_scenario: {DIAGRAMS / 'seed_benchmark.yaml'}\n"
                          f"collision_scenario: {DIAGRAMS / 'collision.yaml'}\n"
                          f"push_scenario: {DIAGRAMS / 'nullspace_push.yaml'}\n"
                          "variants: [{name: ours}]\nconditions: [{name: nominal}]\n")
    before = listening_sockets()
    assert main(["compare", str(comparison), "--out", str(tmp_path / "out"), "--duration", "0.2",
                 "--workers", "0"]) == 0  # in this process, where the replay is watched
    assert (tmp_path / "out" / "nominal" / "ours" / "tracking" / "recording.html").is_file()
    assert len(seen) == 1
    assert_loopback_only(seen[0] - before)
    assert listening_sockets() == before


def test_inspect_serves_on_loopback_by_default(capsys):
    seen = []
    before = listening_sockets()
    result = run_inspect(DIAGRAMS / "interactive.yaml", duration_s=0.1, realtime_rate=0.0,
                         on_step=lambda session: seen.append(listening_sockets()),
                         print_period_s=None)
    assert result.t[-1] == pytest.approx(0.1)
    assert seen and all(s - before for s in seen)
    for sockets in seen:
        assert_loopback_only(sockets - before)
    assert "http://localhost:" in capsys.readouterr().out


def test_inspect_command_line_defaults_to_localhost():
    from nsimp_drake.cli.main import _parser

    args = _parser().parse_args(["inspect", "diagrams/interactive.yaml"])
    assert args.host == LOCALHOST
    assert make_meshcat().web_url().startswith("http://localhost:")


def test_no_meshcat_is_made_outside_meshcat_host():
    """Every server goes through viz.meshcat_host, which binds to localhost by default."""
    offenders = []
    for path in PACKAGE.rglob("*.py"):
        if path.name == "meshcat_host.py":
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if re.search(r"\bMeshcat\(", line):
                offenders.append(f"{path.relative_to(REPO)}:{number}: {line.strip()}")
    assert not offenders


def _commands(html: str) -> list[bytes]:
    """The replay's Meshcat commands, with the random uuids of three.js objects blanked."""
    blobs = re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"', html)
    uuid = re.compile(rb"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")
    return [uuid.sub(b"-" * 36, base64.b64decode(blob)) for blob in blobs]


def test_a_reused_replay_meshcat_holds_nothing_of_the_last_replay(tmp_path):
    collision = load_scenario(DIAGRAMS / "collision.yaml")
    push = load_scenario(DIAGRAMS / "nullspace_push.yaml")
    for scenario in (collision, push):
        shorten(scenario, 0.3)
    log, _ = simulate(collision)
    other, _ = simulate(push)
    fresh = write_recording_html(log, collision, tmp_path / "fresh.html", meshcat=make_meshcat())
    write_recording_html(other, push, tmp_path / "other.html")
    reused = write_recording_html(log, collision, tmp_path / "reused.html")
    fresh_commands, reused_commands = (_commands(p.read_text()) for p in (fresh, reused))
    assert len(fresh_commands) > 10
    assert fresh_commands == reused_commands
    assert _commands((tmp_path / "other.html").read_text()) != fresh_commands


def test_a_replay_on_a_worker_thread_leaves_no_meshcat_for_another_thread(tmp_path):
    """Drake aborts the process when a Meshcat is destroyed on a thread other than its own;
    a Dask worker writes replays on a thread of its own, and the process ends on another."""
    script = (
        "import gc, sys, threading\n"
        "from nsimp_drake.experiments.scenario import load_scenario, shorten\n"
        "from nsimp_drake.experiments.simulation import simulate\n"
        "from nsimp_drake.viz.replay import write_recording_html\n"
        f"scenario = load_scenario({str(DIAGRAMS / 'collision.yaml')!r})\n"
        "shorten(scenario, 0.3)\n"
        "log, _ = simulate(scenario)\n"
        "worker = threading.Thread(target=write_recording_html,\n"
        f"                          args=(log, scenario, {str(tmp_path / 'r.html')!r}))\n"
        "worker.start()\n"
        "worker.join()\n"
        "gc.collect()\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0 and "terminate called" not in done.stderr, done.stderr[-2000:]
    assert (tmp_path / "r.html").stat().st_size > 10_000
