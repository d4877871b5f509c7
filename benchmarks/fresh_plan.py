"""Fresh ``igprm plan`` processes on Willow with its regions file, two source trees
alternating (issue 25's lean fresh start; docs/dropin.md).

    python benchmarks/fresh_plan.py [--runs 9] [--pyc] [--importtime] [--plain] TREE [TREE ...]

A TREE is a ``src`` folder put first on PYTHONPATH (``git worktree add /tmp/base <commit>``
gives one of an older commit) or ``.`` for the installed package. Per tree it prints one
JSON line: the median wall time of ``--runs`` processes after one discarded warm-up (the
plan the bench's ``fresh_regions_command_s`` times: building model, path YAML and Nav2 mask
written), the median CPU time (user + sys, less sensitive to other jobs on the machine)
and peak RSS of those processes, and the 1-minute load average seen;
``--plain`` plans issue 25's command instead (no regions file, the sentence without the
kitchen clause); with ``--importtime`` also the median sum of
the top-level cumulative times of ``python -X importtime`` (imports included in that
inflate it, so compare trees, not absolute figures). ``--pyc`` lets Python keep bytecode
(in /tmp, out of the tree) as an installed package does; without it the environment's
PYTHONDONTWRITEBYTECODE is kept, and every process compiles igprm's sources.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MAP = ROOT / "src/igprm/data/maps/willow-full-0.05.yaml"
REGIONS = ROOT / "src/igprm/data/maps/regions/willow-full-0.05.regions.yaml"
SENTENCE = "keep a safe distance from the walls and avoid the steps, and stay out of the kitchen"
PLAIN_SENTENCE = "keep a safe distance from the walls and avoid the steps"
CODE = "import sys; from igprm.cli import main; sys.exit(main(sys.argv[1:]))"


def _env(tree: str, pyc: bool) -> dict[str, str]:
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    if tree != ".":
        env["PYTHONPATH"] = str(Path(tree).resolve())
    if pyc:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(Path(tempfile.gettempdir()) / "igprm-fresh-plan-pyc")
    return env


def _importtime(stderr: str) -> float:
    total = 0
    for line in stderr.splitlines():
        m = re.match(r"import time:\s+\d+ \|\s+(\d+) \| (\S.*)$", line)
        if m:                                    # top level: no indentation before the name
            total += int(m.group(1))
    return total / 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("trees", nargs="+")
    parser.add_argument("--runs", type=int, default=9)
    parser.add_argument("--pyc", action="store_true")
    parser.add_argument("--importtime", action="store_true")
    parser.add_argument("--plain", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        places = [] if args.plain else ["--regions", str(REGIONS)]
        argv = [sys.executable, "-c", CODE, "plan", "--map", str(MAP), *places, "--start", "12,40", "--goal", "50,8",
                "--instruction", PLAIN_SENTENCE if args.plain else SENTENCE, "--out", f"{tmp}/p.yaml",
                "--nav2-mask", f"{tmp}/m.yaml"]
        wall: dict[str, list[float]] = {t: [] for t in args.trees}
        peak: dict[str, list[float]] = {t: [] for t in args.trees}
        cpu: dict[str, list[float]] = {t: [] for t in args.trees}
        imports: dict[str, list[float]] = {t: [] for t in args.trees}
        loads = []
        for i in range(args.runs + 1):
            for tree in args.trees:
                env = _env(tree, args.pyc)
                t = time.perf_counter()
                proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
                stderr = proc.stderr.read() if proc.stderr else b""
                _, status, usage = os.wait4(proc.pid, 0)
                elapsed = time.perf_counter() - t
                proc.returncode = os.waitstatus_to_exitcode(status)
                if proc.returncode != 0:
                    raise SystemExit(f"{tree}: igprm plan failed: {stderr[-2000:].decode(errors='replace')}")
                if i:
                    wall[tree].append(elapsed)
                    peak[tree].append(usage.ru_maxrss / 1024.0)
                    cpu[tree].append(usage.ru_utime + usage.ru_stime)
                    if args.importtime:
                        probe = subprocess.run([sys.executable, "-X", "importtime", *argv[1:]], capture_output=True,
                                               text=True, env=env)
                        imports[tree].append(_importtime(probe.stderr))
            loads.append(os.getloadavg()[0])
    for tree in args.trees:
        row = {"tree": tree, "pyc": args.pyc, "plain": args.plain, "median_s": round(float(np.median(wall[tree])), 3),
               "runs_s": [round(v, 3) for v in wall[tree]], "cpu_s": round(float(np.median(cpu[tree])), 3),
               "peak_mb": round(float(np.median(peak[tree]))),
               "load_1min": [round(min(loads), 2), round(max(loads), 2)]}
        if args.importtime:
            row["importtime_ms"] = round(float(np.median(imports[tree])))
        print(json.dumps(row))


if __name__ == "__main__":
    main()
