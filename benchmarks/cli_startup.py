"""Start-up of the command line: wall time of fresh `affordpcl` processes, as from the shell.

    PYTHONPATH=python .venv/bin/python benchmarks/cli_startup.py [--runs 7]
        [--tree NAME=PYTHON_DIR ...] [--frame PCD] [--json PATH]

Each case is a new interpreter running what the `affordpcl` script runs
(`from affordpcl.cli import main; sys.exit(main())`) with `PYTHONPATH` set to a tree's
`python/` directory; the cases of every tree are interleaved run by run, so that a
change of the machine's load falls on all of them alike. Reported: the median and the
minimum of `--runs` runs, and the median's ratio to the named baseline of the same run,
`python -c pass` (the interpreter alone), and the median CPU time (user + system).
Targets (issue 12): `--help` and a refused
file <= 0.3 s, `segment` of a real 640 x 480 frame <= 0.6 s.

`--tree before=/tmp/old/python` adds another checkout (e.g. `git archive` of an older
commit, with the built `_core*.so` linked into its `affordpcl/`) to compare in the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_FRAME = HERE.parents[1] / "shared" / "data" / "real" / "mosd_learn" / "learn0.pcd"
ENTRY = "import sys; from affordpcl.cli import main; sys.exit(main())"
BASELINE = "python -c pass"
#: (name, affordpcl arguments, target in seconds); {tmp} and {frame} are filled in.
CASES = (
    ("--help", ["--help"], 0.3),
    ("segment missing.pcd", ["segment", "{tmp}/missing.pcd"], 0.3),
    ("predict builtin notacloud.txt", ["predict", "builtin", "{tmp}/notacloud.txt"], 0.3),
    ("segment <real frame>", ["segment", "{frame}"], 0.6),
)
#: Imports alone, to read the cases by (no target).
REFERENCES = (
    ("python -c 'import numpy'", "import numpy"),
    ("python -c 'import affordpcl._core'", "import affordpcl._core"),
)


def _timed(command, env) -> tuple[float, float]:
    """(wall, CPU) seconds of one process. CPU (user + system, all its threads) is what a
    busy machine inflates least: on an idle one, wall is about CPU for these one-thread runs."""
    start = time.perf_counter()
    child = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, _, usage = os.wait4(child.pid, 0)
    child.returncode = 0  # reaped by wait4; keeps Popen from waiting for it again
    return time.perf_counter() - start, usage.ru_utime + usage.ru_stime


def _commands(trees, tmp, frame):
    """[(tree, case, command, env, target)] of every timed process."""
    commands = [("-", BASELINE, [sys.executable, "-c", "pass"], dict(os.environ), None)]
    for tree, python_dir in trees.items():
        env = {**os.environ, "PYTHONPATH": python_dir}
        for name, code in REFERENCES:
            commands.append((tree, name, [sys.executable, "-c", code], env, None))
        for name, arguments, target in CASES:
            if "{frame}" in arguments and frame is None:
                continue
            filled = [a.format(tmp=tmp, frame=frame) for a in arguments]
            commands.append((tree, name, [sys.executable, "-c", ENTRY, *filled], env, target))
    return commands


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="fresh processes per case")
    parser.add_argument(
        "--tree",
        action="append",
        default=[],
        metavar="NAME=PYTHON_DIR",
        help="a checkout's python/ directory to time (default: this one's, as 'this')",
    )
    parser.add_argument("--frame", type=Path, default=DEFAULT_FRAME, help="a real frame (.pcd)")
    parser.add_argument("--json", type=Path, help="also write the results as JSON")
    args = parser.parse_args()
    trees = dict(spec.split("=", 1) for spec in args.tree) or {"this": str(HERE.parent / "python")}
    frame = args.frame if args.frame.is_file() else None
    if frame is None:
        print(f"no frame at {args.frame}: the segment case is skipped")
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "notacloud.txt").write_text("not a cloud\n")
        commands = _commands(trees, tmp, frame)
        for _tree, _case, command, env, _target in commands:  # warm the file cache
            _timed(command, env)
        load = os.getloadavg()[0]
        times = [[] for _ in commands]
        for _ in range(args.runs):
            for k, (_tree, _case, command, env, _target) in enumerate(commands):
                times[k].append(_timed(command, env))
    walls = [[wall for wall, _ in runs] for runs in times]
    cpus = [[cpu for _, cpu in runs] for runs in times]
    baseline = statistics.median(walls[0])
    print(
        f"median of {args.runs} fresh processes each; load average {load:.1f} before, "
        f"{os.getloadavg()[0]:.1f} after"
    )
    print(
        f"{'tree':>8}  {'case':<36} {'wall s':>7} {'min s':>6} {'x baseline':>10} "
        f"{'CPU s':>6}  target (wall)"
    )
    rows = []
    for (tree, case, _command, _env, target), wall, cpu in zip(commands, walls, cpus):
        median = statistics.median(wall)
        verdict = (
            "" if target is None else f"{target} s " + ("PASS" if median <= target else "FAIL")
        )
        print(
            f"{tree:>8}  {case:<36} {median:7.3f} {min(wall):6.3f} {median / baseline:10.1f} "
            f"{statistics.median(cpu):6.3f}  {verdict}"
        )
        rows.append(
            {"tree": tree, "case": case, "wall_s": wall, "cpu_s": cpu, "median_wall_s": median}
            | ({} if target is None else {"target_s": target, "pass": median <= target})
        )
    if args.json:
        payload = {"baseline": BASELINE, "load_average": load, "rows": rows}
        args.json.write_text(json.dumps(payload, indent=1))


if __name__ == "__main__":
    main()
