"""Reading `.npz` archives that may have been written by anyone: sizes are checked before
anything is decompressed, so a small file cannot make the reader allocate gigabytes
(a zip bomb, or a header that claims a shape its data does not have)."""

from __future__ import annotations

import json
import zipfile

import numpy as np

#: The largest uncompressed archive we read: a JointSVM of 200,000 support vectors of the
#: 288-D descriptor holds about 0.5 GB; four times that is refused as not a model.
MAX_ARCHIVE_BYTES = 2 << 30
#: The JSON metadata of a model is a few kB.
MAX_METADATA_BYTES = 1 << 20


def read_npz(path: str, names, *, metadata: str = "metadata") -> tuple[dict, dict]:
    """(metadata document, {name: array}) of the members `names` and the 0-d string member
    `metadata` of a pickle-free `.npz`; ValueError naming what is wrong otherwise."""
    try:
        with zipfile.ZipFile(path) as archive:
            members = {info.filename: info for info in archive.infolist()}
            wanted = [metadata, *names]
            missing = [n for n in wanted if f"{n}.npy" not in members]
            if missing:
                raise ValueError(f"it has no array {missing[0]!r}")
            total = sum(members[f"{n}.npy"].file_size for n in wanted)
            if total > MAX_ARCHIVE_BYTES:
                raise ValueError(
                    f"its arrays would take {total / 2**30:.1f} GiB "
                    f"(more than the {MAX_ARCHIVE_BYTES >> 30} GiB a model can hold)"
                )
            if members[f"{metadata}.npy"].file_size > MAX_METADATA_BYTES:
                raise ValueError("its metadata is larger than 1 MiB")
            arrays = {n: _read_member(archive, members[f"{n}.npy"]) for n in wanted}
    except zipfile.BadZipFile as error:
        raise ValueError(f"it is not a readable .npz archive ({error})") from None
    except (OSError, EOFError) as error:
        raise ValueError(f"it could not be read ({error})") from None
    text = arrays.pop(metadata)
    if text.shape != () or text.dtype.kind != "U":
        raise ValueError("its metadata is not a JSON string")
    try:
        document = json.loads(str(text))
    except (json.JSONDecodeError, RecursionError) as error:
        raise ValueError(f"its metadata is not valid JSON ({error})") from None
    if not isinstance(document, dict):
        raise ValueError("its metadata is not a JSON object")
    return document, arrays


def _read_member(archive: zipfile.ZipFile, info: zipfile.ZipInfo) -> np.ndarray:
    """One `.npy` member, its header's shape checked against the member's size first."""
    with archive.open(info) as stream:
        try:
            version = np.lib.format.read_magic(stream)
            read_header = (
                np.lib.format.read_array_header_1_0
                if version == (1, 0)
                else np.lib.format.read_array_header_2_0
            )
            shape, fortran, dtype = read_header(stream)
        except ValueError as error:
            raise ValueError(f"array {info.filename!r} has a bad header ({error})") from None
        if dtype.hasobject:
            raise ValueError(f"array {info.filename!r} holds Python objects (pickle)")
        declared = int(np.prod(shape, dtype=object)) * dtype.itemsize
        if declared > info.file_size:
            raise ValueError(
                f"array {info.filename!r} claims shape {shape} ({declared} bytes) "
                f"but holds {info.file_size} bytes"
            )
        data = stream.read(declared)
    if len(data) != declared:
        raise ValueError(f"array {info.filename!r} is truncated")
    array = np.frombuffer(data, dtype=dtype)
    return array.reshape(shape, order="F" if fortran else "C").copy()
