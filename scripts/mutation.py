"""Mutation testing of core Python modules with cosmic-ray (`make mutation`, not `make test`).

Each target is a module, optionally narrowed to some of its functions, and the tests that
should catch its mutants. The package is copied into build/mutation/ (with the compiled
module of the installed package) and cosmic-ray mutates the copy in place, one mutant at a
time, running the target's tests against it: the work tree is never touched. A mutant is
killed when a test fails (or the run times out), survives otherwise; the score is the killed
share. Results: build/mutation/summary.json and one table row per target on stdout.

    python scripts/mutation.py [--only NAME ...] [--timeout S] [--dry-run | --retest]
"""

from __future__ import annotations

import argparse
import ast
import json
import shlex
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WORK = ROOT / "build" / "mutation"

#: name -> (module under python/affordpcl, functions to mutate (None: all), tests).
TARGETS = {
    "similarity": ("evaluate/similarity.py", None, ["test_similarity.py"]),
    "roc": (
        "evaluate/roc.py",
        None,
        ["test_roc_protocol.py", "-k", "not select_model and not balanced_draw"],
    ),
    "confidence": (
        "learn/joint_svm.py",
        [
            "JointSVM._fit_calibration",
            "JointSVM._confidence",
            "JointSVM.predict_scores",
            "_least_squares",
        ],
        ["test_joint_svm_confidence.py"],
    ),
    "confidence_api": (
        "learn/_confidence_api.py",
        None,
        ["test_joint_svm_confidence.py", "test_joint_svm.py"],
    ),
    "bge": (
        "bayes/scores.py",
        ["BGe.log_marginal", "BGe._log_marginal", "BGe._local_score"],
        ["test_bayes_scores.py"],
    ),
}
#: Operator replacements left out: into bit, shift, floor-division, modulo and power operators
#: and into identity tests. On float arrays they mostly raise at once (killed by any test)
#: and were about half of all mutants; the arithmetic and comparison swaps, number changes,
#: negations and boolean swaps remain.
EXCLUDED_OPERATORS = [
    r"core/ReplaceBinaryOperator_\w+_(BitAnd|BitOr|BitXor|LShift|RShift|FloorDiv|Mod|Pow)$",
    r"core/ReplaceComparisonOperator_\w+_(Is|IsNot)$",
]


def _copy_package() -> Path:
    """python/affordpcl -> build/mutation/python/affordpcl, plus the installed _core module."""
    import affordpcl._core as core  # the installed package's (run without PYTHONPATH)

    target = WORK / "python"
    shutil.rmtree(target, ignore_errors=True)
    shutil.copytree(
        ROOT / "python" / "affordpcl",
        target / "affordpcl",
        ignore=shutil.ignore_patterns("__pycache__", "_core*.so"),
    )
    shutil.copy2(core.__file__, target / "affordpcl" / Path(core.__file__).name)
    return target


def _line_ranges(path: Path, names) -> list[str]:
    """'first-last' line ranges of the named functions ("Class.method" or "function")."""
    tree = ast.parse(path.read_text())
    found = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            found[node.name] = node
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    found[f"{node.name}.{item.name}"] = item
    missing = [n for n in names if n not in found]
    if missing:
        raise SystemExit(f"{path}: no function(s) {missing}")
    return [f"{found[n].lineno}-{found[n].end_lineno}" for n in names]


def _toml_list(items) -> str:
    return "[" + ", ".join(json.dumps(str(i)) for i in items) + "]"


def _config(name, module: Path, functions, tests, package: Path, timeout: float) -> Path:
    # cosmic-ray runs the command without a shell: bash gives it the tests directory, where
    # pytest finds conftest.py and the shared helpers, and PYTHONPATH the mutated copy.
    pytest = " ".join([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider"])
    tests = " ".join(shlex.quote(t) for t in tests)
    script = f"cd {ROOT / 'tests'} && PYTHONHASHSEED=0 PYTHONPATH={package} {pytest} {tests}"
    command = f"bash -c {shlex.quote(script)}"
    lines = [
        "[cosmic-ray]",
        f"module-path = {json.dumps(str(module))}",
        f"timeout = {timeout}",
        "excluded-modules = []",
        f"test-command = {json.dumps(command)}",
        "[cosmic-ray.distributor]",
        'name = "local"',
    ]
    lines += [
        "[cosmic-ray.filters.operators-filter]",
        f"exclude-operators = {_toml_list(EXCLUDED_OPERATORS)}",
    ]
    if functions:
        ranges = _line_ranges(module, functions)
        lines += [
            "[cosmic-ray.filters.line-filter]",
            f"lines = {{ {json.dumps(str(module))} = {_toml_list(ranges)} }}",
        ]
    path = WORK / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def _tool(name: str) -> str:
    return str(Path(sys.executable).parent / name)


def _outcomes(session: Path) -> dict:
    """Counts of test outcomes (killed / survived / incompetent) of the mutants that ran."""
    counts: dict = {}
    with sqlite3.connect(session) as db:
        for worker, test in db.execute("SELECT worker_outcome, test_outcome FROM work_results"):
            if str(worker).lower() != "skipped":  # outside the functions narrowed to
                key = str(test).lower()
                counts[key] = counts.get(key, 0) + 1
    return counts


def run(name: str, package: Path, timeout: float, dry_run: bool = False) -> dict:
    module_rel, functions, tests = TARGETS[name]
    module = package / "affordpcl" / module_rel
    config = _config(name, module, functions, tests, package, timeout)
    session = WORK / f"{name}.sqlite"
    session.unlink(missing_ok=True)
    subprocess.run([_tool("cosmic-ray"), "init", str(config), str(session)], check=True)
    subprocess.run([_tool("cr-filter-operators"), str(session), str(config)], check=True)
    if functions:
        subprocess.run(
            [_tool("cr-filter-lines"), "--config", str(config), str(session)], check=True
        )
    if dry_run:
        with sqlite3.connect(session) as db:
            (skipped,) = db.execute("SELECT COUNT(*) FROM work_results").fetchone()
            (items,) = db.execute("SELECT COUNT(*) FROM work_items").fetchone()
        return {"module": module_rel, "functions": functions, "mutants": items - skipped}
    subprocess.run([_tool("cosmic-ray"), "exec", str(config), str(session)], check=True)
    report = subprocess.run(
        [_tool("cr-report"), str(session)], check=True, capture_output=True, text=True
    ).stdout
    (WORK / f"{name}.report.txt").write_text(report)
    counts = _outcomes(session)
    killed, survived = counts.get("killed", 0), counts.get("survived", 0)
    total = killed + survived
    return {
        "module": module_rel,
        "functions": functions,
        "tests": tests,
        "killed": killed,
        "survived": survived,
        "incompetent": counts.get("incompetent", 0),
        "score": killed / total if total else None,
    }


def retest(name: str, package: Path, timeout: float) -> dict:
    """Run the survivors of the target's last session again, against the tests as they are now
    (after tests were added to kill them); the session itself is left as it was."""
    module_rel, functions, tests = TARGETS[name]
    module = package / "affordpcl" / module_rel
    config = _config(name, module, functions, tests, package, timeout)
    command = config.read_text().split("test-command = ", 1)[1].splitlines()[0]
    with sqlite3.connect(WORK / f"{name}.sqlite") as db:
        survivors = db.execute(
            "SELECT s.operator_name, s.occurrence FROM work_results r JOIN mutation_specs s "
            "ON s.job_id = r.job_id WHERE r.test_outcome = 'SURVIVED'"
        ).fetchall()
    still = []
    for operator, occurrence in survivors:
        result = subprocess.run(
            [
                _tool("cosmic-ray"),
                "mutate-and-test",
                str(module),
                operator,
                str(occurrence),
                json.loads(command),
            ],
            check=True,
            capture_output=True,
            text=True,
        )
        if json.loads(result.stdout.strip().splitlines()[-1])["test_outcome"] == "survived":
            still.append(f"{operator} #{occurrence}")
    return {"retested": len(survivors), "still_surviving": still}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=sorted(TARGETS), default=list(TARGETS))
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds per mutant")
    parser.add_argument("--dry-run", action="store_true", help="count the mutants, run none")
    parser.add_argument(
        "--retest", action="store_true", help="run the last session's survivors again"
    )
    args = parser.parse_args(argv)
    WORK.mkdir(parents=True, exist_ok=True)
    package = _copy_package()
    summary_path = WORK / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    if args.retest:
        summary = json.loads(summary_path.read_text())
        for name in args.only:
            summary[name]["retest"] = retest(name, package, args.timeout)
            summary_path.write_text(json.dumps(summary, indent=2))
            r = summary[name]
            left = len(r["retest"]["still_surviving"])
            score = (r["killed"] + r["survived"] - left) / (r["killed"] + r["survived"])
            print(f"{name}: {left} of {r['survived']} survivors left, score {100 * score:.1f} %")
        return 0
    if args.dry_run:
        for name in args.only:
            print(run(name, package, args.timeout, dry_run=True))
        return 0
    for name in args.only:
        summary[name] = run(name, package, args.timeout)
        summary_path.write_text(json.dumps(summary, indent=2))
        r = summary[name]
        score = "-" if r["score"] is None else f"{100 * r['score']:.1f} %"
        print(f"{name}: {r['killed']} killed, {r['survived']} survived, score {score}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
