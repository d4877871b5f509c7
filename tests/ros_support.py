"""Starting ROS 2 processes for the tests: every one gets the loopback-only DDS set-up
(igprm.ros.env.check_loopback refuses to start one without it) and the test module's own
ROS_DOMAIN_ID. The test process itself never imports rclpy."""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Mapping, Sequence

import pytest

from igprm.ros.env import check_loopback, interfaces_prefix, loopback_environment

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "tests" / "ros_scripts"
MAPS = ROOT / "src" / "igprm" / "data" / "maps"
WILLOW = MAPS / "willow-full-0.05.yaml"
WILLOW_REGIONS = MAPS / "regions" / "willow-full-0.05.regions.yaml"

HAVE_ROS = importlib.util.find_spec("rclpy") is not None
needs_ros = pytest.mark.skipif(not HAVE_ROS, reason="ROS 2 Jazzy's wheels are not installed (make ros, or "
                                                    "pip install 'igprm[ros]')")
needs_nav2_msgs = pytest.mark.skipif(interfaces_prefix() is None,
                                     reason="nav2_msgs (ComputePathToPose) is not built: make ros")

_used: set[int] = set()


def domain_id() -> int:
    """A ROS_DOMAIN_ID of this test process's own (1..101, from the pid, one per call)."""
    base = os.getpid() % 90
    for k in range(101):
        d = 1 + (base + k) % 101
        if d not in _used:
            _used.add(d)
            return d
    raise RuntimeError("no ROS_DOMAIN_ID left")


def ros_env(domain: int) -> dict[str, str]:
    """The environment of a ROS 2 process of the tests (loopback set-up, ``domain``)."""
    env = loopback_environment(domain)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT / "src"), env.get("PYTHONPATH", "")) if p)
    env.pop("RMW_IMPLEMENTATION", None)
    return env


def start(args: Sequence[str], env: Mapping[str, str], log: Path) -> subprocess.Popen:
    """Start a ROS 2 process (``python ARGS``); refused unless ``env`` keeps DDS on loopback."""
    check_loopback(env)
    fh = open(log, "w")
    return subprocess.Popen([sys.executable, *args], env=dict(env), stdout=fh, stderr=subprocess.STDOUT,
                            cwd=ROOT, start_new_session=True)


def stop(proc: subprocess.Popen, timeout: float = 10.0) -> int:
    """SIGINT, then SIGKILL after ``timeout``; the exit code."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


def run_client(mode: str, env: Mapping[str, str], *args: str, timeout: float = 300.0) -> dict:
    """Run tests/ros_scripts/client.py MODE ARGS to the end; its JSON line."""
    check_loopback(env)
    t = time.perf_counter()
    done = subprocess.run([sys.executable, str(SCRIPTS / "client.py"), mode, *args], env=dict(env), cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, f"client {mode} failed ({time.perf_counter() - t:.1f} s):\n{done.stderr[-3000:]}"
    return json.loads(done.stdout.strip().splitlines()[-1])


def node_args(*params: str) -> list[str]:
    """``-m igprm.ros --ros-args -p P ...``"""
    out = ["-m", "igprm.ros", "--ros-args"]
    for p in params:
        out += ["-p", p]
    return out
