"""The `affordpcl` command line.

One module per verb (`cli/<verb>.py`, each with `add_parser(verbs)` and
`run(args)`); every verb has --help, --seed and --json PATH. Errors in the
user's input (a missing or corrupt file, an absurd parameter) end the command
with exit code 2 and one line on stderr naming what was wrong.
"""

from __future__ import annotations

import argparse
import sys

from .. import __version__
from ..parallel import on_cluster
from . import (
    demo,
    evaluate,
    evaluate_replacement,
    evaluate_segmentation,
    explore,
    learn_bn,
    plan,
    predict,
    replace,
    segment,
    train,
)
from ._common import check_output_files
from ._quiet import quiet_imports

# The order of `affordpcl --help`: the main job first.
VERBS = (
    demo,
    replace,
    plan,
    segment,
    train,
    predict,
    evaluate,
    evaluate_replacement,
    evaluate_segmentation,
    learn_bn,
    explore,
)


class _Parser(argparse.ArgumentParser):
    """argparse's parser with its errors on one line, as every other error of the command line
    (argparse prints the whole usage before the error: eight lines for `train`). The verbs'
    parsers are of this class too (`add_subparsers` makes them of its parser's class)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="affordpcl",
        description="What is an unknown object for? Affordances from RGB-D clouds.",
    )
    parser.add_argument("--version", action="version", version=f"affordpcl {__version__}")
    verbs = parser.add_subparsers(dest="verb", required=True, metavar="VERB")
    for verb in VERBS:
        verb.add_parser(verbs)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        check_output_files(args)
        # no pybullet banner before a one-line error
        with quiet_imports(), on_cluster(getattr(args, "scheduler", None)):
            return args.run(args)
    except (ValueError, TypeError, OSError) as error:
        print(f"affordpcl {args.verb}: error: {error}", file=sys.stderr)
        return 2
