"""Reading files written by others without trusting their kind, size or header."""

from __future__ import annotations

import math
import os
import zipfile
import zlib
from pathlib import Path
from tokenize import TokenError

import numpy as np

from ._paths import require_regular_file

# A member of an .npz may be deflated, so its declared size, not the file's, is what reading it
# takes. Deflate unpacks at most 1032 bytes per byte: a member declaring more than this ratio (a
# real cloud or model compresses far less) is refused, unless it is small anyway.
NPZ_MAX_RATIO = 100
NPZ_SMALL_BYTES = 64 << 20


def read_small_text(path, *, limit: int, what: str, encoding: str = "utf-8") -> str:
    """The text of `path`, refused before any parsing when it is missing, not a regular file,
    over `limit` bytes or not text in `encoding`. `what` names the kind of file in errors."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{what} file {path} does not exist")
    require_regular_file(path)
    with open(path, "rb") as stream:
        # One byte past the limit: the size on disk may change while reading.
        data = stream.read(limit + 1)
    if len(data) > limit:
        raise ValueError(f"{path}: larger than {limit} bytes, not a {what} file")
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        raise ValueError(f"{path}: line {line}: not UTF-8 text") from None


def read_npy(path) -> np.ndarray:
    """The array of an .npy file, its header checked against the file's size before anything
    is allocated; never unpickled."""
    path = os.fsdecode(path)  # bytes too: zipfile takes a bytes path for a file object
    require_regular_file(path)
    with open(path, "rb") as stream:
        return _read_array(stream, os.path.getsize(path), f"'{path}'")


def read_npz(path, *, required=(), optional=()) -> dict:
    """{name: array} of the `required` and `optional` members of an .npz file (np.savez's
    `name.npy`), each checked as read_npy checks a file, and refused when it claims to unpack
    to far more than it stores (a zip bomb)."""
    path = os.fsdecode(path)
    require_regular_file(path)
    where = f"'{path}'"
    arrays = {}
    try:
        with zipfile.ZipFile(path) as archive:
            members = {info.filename.removesuffix(".npy"): info for info in archive.infolist()}
            missing = [name for name in required if name not in members]
            if missing:
                raise ValueError(
                    f"{where} has no '{missing[0]}' array (it holds {sorted(members)})"
                )
            for name in (*required, *(name for name in optional if name in members)):
                info = members[name]
                member = f"{where} member '{info.filename}'"
                if info.file_size > max(NPZ_SMALL_BYTES, NPZ_MAX_RATIO * info.compress_size):
                    raise ValueError(
                        f"{member} claims to unpack {info.compress_size} bytes to "
                        f"{info.file_size}: no array compresses so well (a zip bomb?)"
                    )
                with archive.open(info) as stream:
                    arrays[name] = _read_array(stream, info.file_size, member)
    except (zipfile.BadZipFile, zlib.error, EOFError, NotImplementedError) as error:
        raise ValueError(
            f"{where} is not a valid .npz file (a damaged zip archive): {error}"
        ) from None
    return arrays


def _read_array(stream, size: int, where: str) -> np.ndarray:
    """The .npy array at the start of `stream`, which holds `size` bytes in all."""
    try:
        version = np.lib.format.read_magic(stream)
        if version == (1, 0):
            shape, fortran_order, dtype = np.lib.format.read_array_header_1_0(stream)
        elif version == (2, 0):
            shape, fortran_order, dtype = np.lib.format.read_array_header_2_0(stream)
        else:
            raise ValueError(f"format version {version[0]}.{version[1]} is not read here")
    # numpy parses the header as a Python literal: a mutated one raises what its tokenizer
    # and parser raise.
    except (ValueError, EOFError, SyntaxError, TypeError, TokenError, RecursionError) as error:
        raise ValueError(f"{where} is not a NumPy array: {error}") from None
    if dtype.hasobject:
        raise ValueError(
            f"{where} holds pickled Python objects, which affordpcl never unpickles "
            "(it is no array of numbers)"
        )
    count = math.prod(shape)
    expected, present = count * dtype.itemsize, size - stream.tell()
    if expected != present:
        raise ValueError(
            f"{where} declares an array of shape {shape} ({dtype}, {expected} bytes) "
            f"but holds {present} bytes of data"
        )
    array = np.empty(count, dtype)
    if stream.readinto(memoryview(array.view(np.uint8))) != expected:
        raise ValueError(f"{where} is truncated: fewer data bytes than its header declares")
    return array.reshape(shape, order="F" if fortran_order else "C")
