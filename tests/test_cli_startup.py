"""What the command line does before any work: its help and its refusals import no heavy
library (they answer in a fraction of a second), and a refusal is one line on stderr, even from
the verbs that drive pybullet, whose import prints a banner from C."""

import json
import subprocess
import sys

import pytest

#: What `--help` and a refused file must not import (each costs 0.05-3 s at start-up).
HEAVY = (
    "numpy",
    "affordpcl._core",
    "scipy",
    "sklearn",
    "pgmpy",
    "pandas",
    "matplotlib",
    "pybullet",
    "joblib",
)


def _imported_heavy(argv) -> tuple[int, list]:
    """(exit code, heavy modules imported) of main(argv) in a fresh interpreter."""
    code = (
        "import json, sys\n"
        "from affordpcl.cli import main\n"
        "try:\n    code = main(json.loads(sys.argv[1]))\n"
        "except SystemExit as stop:\n    code = stop.code\n"
        f"heavy = [m for m in {HEAVY!r} if m in sys.modules]\n"
        "print(json.dumps([code, heavy]), file=sys.stderr)\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code, json.dumps(argv)], capture_output=True, text=True, timeout=60
    )
    return tuple(json.loads(result.stderr.splitlines()[-1]))


@pytest.mark.parametrize(
    "argv",
    [["--help"], ["segment", "--help"], ["evaluate", "--help"], ["plan", "--help"]],
    ids=" ".join,
)
def test_help_imports_no_heavy_module(argv):
    assert _imported_heavy(argv) == (0, [])


@pytest.mark.parametrize(
    "argv",
    [
        ["segment", "{tmp}/missing.pcd"],
        ["segment", "{tmp}/notacloud.txt"],
        ["predict", "builtin", "{tmp}/notacloud.txt"],
        ["predict", "{tmp}/notacloud.txt", "builtin"],  # swapped: 'builtin' is no cloud file
        ["replace", "{tmp}/notacloud.txt", "--needs", "pour_into"],
        ["plan", "--task", "cube-into-bowl", "--scene", "{tmp}/missing.pcd"],
    ],
    ids=lambda argv: " ".join(argv).replace("{tmp}/", ""),
)
def test_a_refused_file_imports_no_heavy_module(argv, tmp_path):
    (tmp_path / "notacloud.txt").write_text("hello\n")
    assert _imported_heavy([a.format(tmp=tmp_path) for a in argv]) == (2, [])


@pytest.mark.parametrize(
    "argv",
    [
        ["explore", "--scenario", "objects", "--interactions", "2", "--out", "{tmp}/no/log.csv"],
        ["segment", "{tmp}/scene.pcd", "--json", "{tmp}"],
        ["train", "--corpus", "builtin", "--out", "{tmp}/no/model.npz"],
    ],
    ids=lambda argv: " ".join(argv).replace("{tmp}/", ""),
)
def test_an_output_file_that_cannot_be_written_is_refused_before_any_work(argv, tmp_path):
    """explore once ran its interactions, and then failed to write the log."""
    (tmp_path / "scene.pcd").write_text("a cloud file would be read, importing numpy\n")
    assert _imported_heavy([a.format(tmp=tmp_path) for a in argv]) == (2, [])


# Bad input to the verbs that import pybullet (through affordpcl.robot or affordpcl.sim)
# before they can tell the input is bad, and the start of the error they must print.
PYBULLET_VERBS = [
    (["explore", "--scenario", "nope", "--interactions", "3", "--out", "{tmp}/log.csv"], "unknown"),
    (["explore", "--scenario", "objects", "--interactions", "0", "--out", "{tmp}/log.csv"], "n_"),
    (["plan", "--task", "nope", "--simulate", "1"], "unknown task"),
    (["plan", "--task", "cube-into-bowl", "--simulate", "1", "--objects", "0"], "--objects"),
    (["plan", "--task", "cube-into-bowl", "--scene", "{tmp}/missing.pcd"], "no such cloud"),
    (["evaluate-replacement", "--test-corpus", "{tmp}", "--execute"], "corpus"),
]


@pytest.mark.parametrize(
    "argv, message", PYBULLET_VERBS, ids=[" ".join(a[:3]) for a, _ in PYBULLET_VERBS]
)
def test_bad_input_is_one_line_on_stderr(argv, message, tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "affordpcl.cli", *(a.format(tmp=tmp_path) for a in argv)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2, result.stderr
    assert result.stderr.splitlines() == [result.stderr.rstrip("\n")], result.stderr
    assert result.stderr.startswith(f"affordpcl {argv[0]}: error: {message}"), result.stderr


def test_the_quiet_import_keeps_stderr_and_pybullet_working():
    """The banner goes; what is written to stderr after the import, and pybullet, remain."""
    code = (
        "import os, sys\n"
        "from affordpcl.cli._quiet import quiet_imports\n"
        "with quiet_imports():\n    import pybullet\n"
        "client = pybullet.connect(pybullet.DIRECT)\n"
        "assert pybullet.isConnected(client)\n"
        "os.write(2, b'after\\n')\n"
        "print('python after', file=sys.stderr)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stderr == "after\npython after\n"


@pytest.mark.parametrize(
    "argv, message",
    [
        (["frobnicate"], "affordpcl: error: argument VERB: invalid choice: 'frobnicate'"),
        (["segment", "x.pcd", "--voxel-size", "abc"], "affordpcl segment: error: argument --vox"),
        (["train", "--out", "m.npz"], "affordpcl train: error: the following arguments are"),
    ],
    ids=lambda value: value[0] if isinstance(value, list) else "",
)
def test_a_refused_argument_is_one_line_with_where_to_look(argv, message):
    """argparse printed its whole usage first (eight lines for train)."""
    result = subprocess.run(
        [sys.executable, "-m", "affordpcl.cli", *argv], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 2
    assert len(result.stderr.splitlines()) == 1, result.stderr
    assert result.stderr.startswith(message), result.stderr
    assert result.stderr.rstrip().endswith("--help)"), result.stderr
