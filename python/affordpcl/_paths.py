"""Checks of a path a user gave, made before anything reads the file. Free to import (no numpy,
no C++ core): the command line runs them first, so that a missing, special or unknown file is
refused at once rather than after the libraries that would read it have loaded."""

from __future__ import annotations

import os

#: The cloud formats `cloud.load_cloud` reads.
CLOUD_SUFFIXES = (".pcd", ".ply", ".npy", ".npz")


def require_regular_file(path) -> None:
    """Refuse what is not a regular file before opening it: reading a named pipe waits for a
    writer that may never come, and a device such as /dev/zero never ends."""
    if not os.path.isfile(path):
        raise ValueError(
            f"'{os.fsdecode(path)}' is not a regular file (a directory, pipe or device)"
        )


def suffix(path) -> str:
    """The lower-case extension of `path` (str or bytes), with its dot."""
    return os.path.splitext(os.fsdecode(path))[1].lower()


def cloud_suffix(path) -> str:
    """The format (`CLOUD_SUFFIXES`) of the cloud file `path`: FileNotFoundError when it is
    missing, IsADirectoryError for a directory, ValueError for another special file or an
    unknown extension."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"no such cloud file: '{os.fsdecode(path)}'")
    if os.path.isdir(path):
        raise IsADirectoryError(f"'{os.fsdecode(path)}' is a directory, not a cloud file")
    require_regular_file(path)
    kind = suffix(path)
    if kind not in CLOUD_SUFFIXES:
        raise ValueError(
            f"unknown cloud format '{kind}' of '{os.fsdecode(path)}'"
            f" (expected {', '.join(CLOUD_SUFFIXES)})"
        )
    return kind
