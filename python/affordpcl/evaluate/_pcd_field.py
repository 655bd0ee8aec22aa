"""One integer field of a PCD file (a per-point ground-truth label), read in Python.

`affordpcl.cloud.load_cloud` returns points and colours only; PCL's reader
behind it drops every other field. Segmentation scoring needs the labels that
labelled data sets keep in an extra field (mOSD's `label`), so this module
reads that one field, for the three PCD encodings (ascii, binary,
binary_compressed). It is a stopgap: once `load_cloud` returns extra fields
(issue 10, part 3) scoring should take them from there and this module go.

binary_compressed stores the fields one after another (all labels, then all
x, ...) in one LZF stream; decompression stops at the end of the wanted field,
so a leading `label` field costs a few tens of milliseconds in pure Python.
"""

from __future__ import annotations

import numpy as np

_INTEGER_TYPES = {"U": "u", "I": "i"}


def read_pcd_field(path: str, name: str) -> np.ndarray:
    """The values of integer field `name`, one per point in file order, as int64.

    Raises ValueError when the file is not a PCD file, has no field `name`, or
    the field does not hold one integer per point.
    """
    with open(path, "rb") as stream:
        header, data = _split_header(stream.read(), path)
    fields = header["FIELDS"]
    if name not in fields:
        raise ValueError(f"'{path}' has no field '{name}' (its fields: {' '.join(fields)})")
    k = fields.index(name)
    sizes = [int(v) for v in header["SIZE"]]
    counts = [int(v) for v in header.get("COUNT", ["1"] * len(fields))]
    kind = header["TYPE"][k]
    if kind not in _INTEGER_TYPES or counts[k] != 1 or sizes[k] not in (1, 2, 4, 8):
        raise ValueError(
            f"field '{name}' of '{path}' is not an integer label per point "
            f"(TYPE {kind}, SIZE {sizes[k]}, COUNT {counts[k]})"
        )
    dtype = np.dtype(f"<{_INTEGER_TYPES[kind]}{sizes[k]}")
    n_points = int(header["POINTS"][0])
    encoding = header["DATA"][0]
    if encoding == "ascii":
        values = _ascii_column(data, sum(counts[:k]), n_points, path)
    elif encoding == "binary":
        record = sum(s * c for s, c in zip(sizes, counts))
        offset = sum(s * c for s, c in zip(sizes[:k], counts[:k]))
        raw = _exactly(data, n_points * record, path)
        values = raw.reshape(n_points, record)[:, offset : offset + sizes[k]].copy().view(dtype)
    elif encoding == "binary_compressed":
        start = n_points * sum(s * c for s, c in zip(sizes[:k], counts[:k]))
        values = np.frombuffer(_lzf_prefix(data, start + n_points * sizes[k], path)[start:], dtype)
    else:
        raise ValueError(f"'{path}' has an unknown PCD DATA encoding '{encoding}'")
    return values.reshape(-1).astype(np.int64)


def _split_header(content: bytes, path: str) -> tuple[dict, bytes]:
    """{keyword: values} of the header lines up to DATA, and the bytes after that line."""
    header, position = {}, 0
    while "DATA" not in header:
        end = content.find(b"\n", position)
        if end < 0:
            raise ValueError(f"'{path}' is not a PCD file (no DATA line in its header)")
        words = content[position:end].decode("ascii", errors="replace").split()
        position = end + 1
        if words and not words[0].startswith("#"):
            header[words[0].upper()] = words[1:]
    required = ("FIELDS", "SIZE", "TYPE", "POINTS", "DATA")
    if any(not header.get(key) for key in required) or not (
        len(header["FIELDS"]) == len(header["SIZE"]) == len(header["TYPE"])
    ):
        raise ValueError(f"'{path}' has an invalid PCD header")
    return header, content[position:]


def _exactly(data: bytes, n_bytes: int, path: str) -> np.ndarray:
    """The first n_bytes of data as uint8, or ValueError when there are fewer."""
    if len(data) < n_bytes:
        raise ValueError(f"'{path}' is truncated ({len(data)} of {n_bytes} data bytes)")
    return np.frombuffer(data, np.uint8, count=n_bytes)


def _ascii_column(data: bytes, column: int, n_points: int, path: str) -> np.ndarray:
    lines = data.decode("ascii", errors="replace").split("\n")
    rows = [line.split() for line in lines if line.strip()]
    if len(rows) < n_points or any(len(row) <= column for row in rows[:n_points]):
        raise ValueError(f"'{path}' is truncated or has short ASCII rows")
    try:
        return np.array([int(row[column]) for row in rows[:n_points]], dtype=np.int64)
    except ValueError as error:
        raise ValueError(f"'{path}' holds a non-integer label: {error}") from error


def _lzf_prefix(data: bytes, n_bytes: int, path: str) -> bytes:
    """The first n_bytes of PCL's LZF-compressed data block (sizes header included in data)."""
    if len(data) < 8:
        raise ValueError(f"'{path}' is truncated (no compressed block)")
    compressed_size, raw_size = (int(v) for v in np.frombuffer(data[:8], "<u4"))
    if raw_size < n_bytes or len(data) < 8 + compressed_size:
        raise ValueError(f"'{path}' is truncated or its compressed block is too small")
    stream, out, i = data[8 : 8 + compressed_size], bytearray(), 0
    # LZF: a control byte below 32 starts a literal run of control + 1 bytes;
    # otherwise its top 3 bits (7: plus the next byte) + 2 give a length and its
    # low 5 bits with the next byte a distance back into the output to copy from.
    while len(out) < n_bytes:
        if i >= len(stream):
            raise ValueError(f"'{path}' has a corrupt compressed block")
        control = stream[i]
        i += 1
        if control < 32:
            out += stream[i : i + control + 1]
            i += control + 1
            continue
        length = control >> 5
        if length == 7:
            length += stream[i]
            i += 1
        length += 2
        distance = ((control & 31) << 8) + stream[i] + 1
        i += 1
        if distance > len(out):
            raise ValueError(f"'{path}' has a corrupt compressed block")
        start = len(out) - distance
        # A copy may overlap its own output (runs of one label): repeat the period.
        period = out[start:]
        out += (period * (length // distance + 1))[:length]
    return bytes(out[:n_bytes])
