"""pybullet without its start-up banner.

Importing pybullet writes "pybullet build time: ..." to file descriptor 2 from C, which
`sys.stderr` does not see. A verb that imports it (explore, plan, demo, the replacement jobs)
would print that line before its own one-line error. While the command line runs, an import
hook loads pybullet with descriptor 2 pointed at /dev/null for the length of the import
only: nothing is imported ahead of need, and any error of the import itself still raises.
"""

from __future__ import annotations

import contextlib
import importlib.abc
import importlib.machinery
import os
import sys

QUIET_MODULES = ("pybullet",)


@contextlib.contextmanager
def stderr_silenced():
    """File descriptor 2 on /dev/null inside the block, restored after it even on errors
    (left as it is when there is none: a process started with stderr closed)."""
    if sys.stderr is not None:  # None when the process was started without a stderr
        sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, 2)
        finally:
            os.close(null)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


class _QuietLoader(importlib.abc.Loader):
    """Runs another loader's steps with stderr silenced (an extension module prints in its
    init function, which create_module calls)."""

    def __init__(self, loader):
        self._loader = loader

    def create_module(self, spec):
        with stderr_silenced():
            return self._loader.create_module(spec)

    def exec_module(self, module):
        with stderr_silenced():
            self._loader.exec_module(module)

    def __getattr__(self, name):  # anything else a loader offers (get_filename, ...)
        return getattr(self._loader, name)


class QuietImports(importlib.abc.MetaPathFinder):
    """Meta path finder: the modules of QUIET_MODULES, found as usual, loaded quietly."""

    def find_spec(self, name, path=None, target=None):
        if name not in QUIET_MODULES:
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path, target)
        if spec is not None and spec.loader is not None:
            spec.loader = _QuietLoader(spec.loader)
        return spec


@contextlib.contextmanager
def quiet_imports():
    """The QuietImports hook installed inside the block (once, however deeply nested)."""
    if any(isinstance(finder, QuietImports) for finder in sys.meta_path):
        yield
        return
    finder = QuietImports()
    sys.meta_path.insert(0, finder)
    try:
        yield
    finally:
        sys.meta_path.remove(finder)
