"""The robot's memory of known objects: object kinds and the affordances they offer.

Paper 1 (section 4.6, Fig. 4b) plans from an *assumed memory state*: the
objects a task expects, with their known affordances (the ROAR repository of
its ref. [7]). When an expected object is missing, the affordances memory
holds for its kind are what a replacement has to offer.

A memory file is JSON, small and versioned::

    {"format": "affordpcl-memory", "version": 1,
     "description": "optional free text",
     "kinds": {"bowl": {"affordances": ["pour_into", "drop_into", ...],
                        "description": "optional free text"}, ...}}

`load_memory` reads it strictly: a malformed file is refused with a ValueError
naming the file and the line at fault. Nothing but JSON is ever parsed (no
pickle), and a file over MAX_BYTES is refused before it is parsed.

The built-in memory (`builtin_memory`, the package's ``data/memory.json``)
labels kitchen kinds by the rules of the shared scanned corpus
(``procedural/labels.py``). It leaves drop_null out: that label follows the
object's material (a ceramic bowl is fragile, a plastic one is not), not its
kind, so no kind can promise it.
"""

from __future__ import annotations

import functools
import json
import os
import re
import tempfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from json.decoder import scanstring
from pathlib import Path
from types import MappingProxyType
from typing import Optional

from ._files import read_small_text
from .corpus.affordances import AFFORDANCES

FORMAT = "affordpcl-memory"
VERSION = 1

#: Largest memory file read (bytes): a memory of object kinds is a few kB, so
#: anything bigger is not one, and refusing it early bounds time and memory.
MAX_BYTES = 1_000_000

BUILTIN_PATH = Path(__file__).resolve().parent / "data" / "memory.json"

# Kind names become planner object attributes and CLI words: keep them plain.
_KIND_NAME = re.compile(r"^[a-z][a-z0-9_\-]*$")
_TOP_KEYS = ("format", "version", "description", "kinds")
_KIND_KEYS = ("affordances", "description")


@dataclass(frozen=True)
class ObjectMemory:
    """Known object kinds, each with the affordances every object of that kind offers.

    Parameters
    ----------
    kinds : mapping of str to iterable of str
        Kind name -> affordance names (from AFFORDANCES, at least one).
    descriptions : mapping of str to str, optional
        Kind name -> free text; kinds left out have none.

    Raises
    ------
    ValueError
        For a bad kind name, an empty or unknown affordance, or a description
        of a kind that is not in `kinds`.
    """

    kinds: Mapping[str, frozenset]
    descriptions: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self):
        # Frozen and sorted copies: a memory is shared (builtin_memory is
        # cached), so no caller may change it under another one.
        kinds = {name: _checked_kind(name, names) for name, names in self.kinds.items()}
        extra = sorted(set(self.descriptions) - set(kinds))
        if extra:
            raise ValueError(f"descriptions of unknown kinds {extra}")
        for name, text in self.descriptions.items():
            if not isinstance(text, str):
                raise ValueError(f"kind {name!r}: description must be a string, got {text!r}")
        object.__setattr__(self, "kinds", MappingProxyType(dict(sorted(kinds.items()))))
        object.__setattr__(
            self, "descriptions", MappingProxyType(dict(sorted(self.descriptions.items())))
        )

    @property
    def kind_names(self) -> tuple:
        """The known kinds, sorted."""
        return tuple(self.kinds)

    def __contains__(self, kind) -> bool:
        return kind in self.kinds

    def __len__(self) -> int:
        return len(self.kinds)

    def needs_of(self, kind: str) -> frozenset:
        """The affordances memory holds for `kind`: what a replacement must offer.

        Raises
        ------
        ValueError
            For a kind memory does not know; the message lists the known kinds.
        """
        if kind not in self.kinds:
            raise ValueError(
                f"unknown object kind {kind!r} (known kinds: {', '.join(self.kinds) or 'none'})"
            )
        return self.kinds[kind]

    def with_kinds(
        self,
        kinds: Mapping[str, Iterable[str]],
        *,
        descriptions: Optional[Mapping[str, str]] = None,
        override: bool = False,
    ) -> ObjectMemory:
        """A new memory with `kinds` added (this one is left unchanged).

        Parameters
        ----------
        kinds : mapping of str to iterable of str
            Kind name -> affordance names.
        descriptions : mapping of str to str, optional
            Descriptions of the added kinds.
        override : bool, default False
            Let an added kind redefine a known kind's affordances. Without it a
            redefinition is refused, so that a user file cannot silently change
            what the robot believes of a bowl.

        Raises
        ------
        ValueError
            For a conflicting redefinition (without `override`) or a bad kind.
        """
        added = {name: _checked_kind(name, names) for name, names in kinds.items()}
        if not override:
            _refuse_conflicts(self.kinds, added)
        merged_descriptions = dict(self.descriptions)
        for name in added:
            # A redefined kind keeps no stale description of its old labels.
            if override and name in self.kinds and self.kinds[name] != added[name]:
                merged_descriptions.pop(name, None)
        merged_descriptions.update(descriptions or {})
        return ObjectMemory({**self.kinds, **added}, merged_descriptions)

    def merge(self, other: ObjectMemory, *, override: bool = False) -> ObjectMemory:
        """This memory extended with every kind of `other` (see `with_kinds`)."""
        return self.with_kinds(
            other.kinds, descriptions=dict(other.descriptions), override=override
        )

    def to_dict(self) -> dict:
        """The memory as the JSON document `save` writes."""
        kinds = {}
        for name, names in self.kinds.items():
            entry = {"affordances": [a for a in AFFORDANCES if a in names]}
            if name in self.descriptions:
                entry["description"] = self.descriptions[name]
            kinds[name] = entry
        return {"format": FORMAT, "version": VERSION, "kinds": kinds}

    def save(self, path) -> Path:
        """Write the memory to `path` as JSON (atomically: a reader never sees half a file).

        Returns
        -------
        Path
            The path written.
        """
        path = Path(path)
        text = dumps_memory(self.to_dict())
        handle, temporary = tempfile.mkstemp(
            dir=path.parent or ".", prefix=path.name, suffix=".tmp"
        )
        try:
            with os.fdopen(handle, "w", encoding="utf-8") as stream:
                stream.write(text)
            os.replace(temporary, path)
        except BaseException:
            os.unlink(temporary)
            raise
        return path


def dumps_memory(document: dict) -> str:
    """The JSON text of a memory document: one line per key, a kind's labels on one line.

    Short lines keep diffs of a memory file readable and let a load error's line
    number point at one kind.
    """
    lines = ["{"]
    for key, value in document.items():
        if key != "kinds":
            lines.append(f"  {json.dumps(key)}: {json.dumps(value)},")
    lines.append('  "kinds": {')
    kinds = list(document["kinds"].items())
    for position, (name, entry) in enumerate(kinds):
        members = [f"    {json.dumps(name)}: {{"]
        members += [
            f"      {json.dumps(key)}: {json.dumps(value)}," for key, value in entry.items()
        ]
        members[-1] = members[-1].rstrip(",")
        members.append("    }" + ("," if position + 1 < len(kinds) else ""))
        lines += members
    lines += ["  }", "}"]
    return "\n".join(lines) + "\n"


def _checked_kind(name, names) -> frozenset:
    """The affordance set of kind `name`, checked; ValueError names what is wrong."""
    if not isinstance(name, str) or not _KIND_NAME.match(name):
        raise ValueError(
            f"bad kind name {name!r}: use lower-case letters, digits, '_' "
            f"and '-', starting with a letter"
        )
    if isinstance(names, str) or not isinstance(names, Iterable):
        raise ValueError(f"kind {name!r}: affordances must be a list of names, got {names!r}")
    names = list(names)
    unknown = [a for a in names if a not in AFFORDANCES]
    if unknown:
        raise ValueError(
            f"kind {name!r}: unknown affordances {unknown} (valid: {', '.join(AFFORDANCES)})"
        )
    if not names:
        raise ValueError(f"kind {name!r}: no affordances")
    return frozenset(names)


def _refuse_conflicts(known: Mapping[str, frozenset], added: Mapping[str, frozenset]):
    """Raise ValueError if `added` gives a known kind other affordances."""
    for name, names in added.items():
        if name in known and known[name] != names:
            raise ValueError(
                f"kind {name!r} is already known with affordances {sorted(known[name])}, "
                f"not {sorted(names)} (pass override=True to redefine it)"
            )


# --------------------------------------------------------------------------- reading


class _Located(ValueError):
    """A schema error at a character offset of the text (turned into a line later)."""

    def __init__(self, offset: int, message: str):
        super().__init__(message)
        self.offset = offset


def load_memory(path) -> ObjectMemory:
    """Read a memory file, strictly.

    Parameters
    ----------
    path : str or Path
        A JSON file in the format of this module's docstring.

    Returns
    -------
    ObjectMemory

    Raises
    ------
    FileNotFoundError
        If `path` does not exist.
    ValueError
        For a file over MAX_BYTES, text that is not UTF-8 or not JSON, a wrong
        format or version, a missing, repeated or unknown key, or an unknown
        affordance. The message names the file and the line at fault.
    """
    path = Path(path)
    text = read_small_text(path, limit=MAX_BYTES, what="memory")
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        raise ValueError(
            f"{path}: line {error.lineno}, column {error.colno}: not valid JSON: {error.msg}"
        ) from None
    except RecursionError:
        raise ValueError(f"{path}: nested too deeply to be a memory of object kinds") from None
    try:
        places = _value_offsets(text)
        return _memory_from(document, places)
    except _Located as error:
        raise ValueError(f"{path}: line {_line(text, error.offset)}: {error}") from None


def _line(text: str, offset: int) -> int:
    return text.count("\n", 0, offset) + 1


def _value_offsets(text: str) -> dict:
    """Offset of every member key and array item of a valid JSON text, by its path.

    json.loads keeps no positions, so this walks the (already valid) text once
    more, which also catches a repeated key, which json.loads would silently
    let win.
    """
    offsets = {(): _skip_space(text, 0)}
    _walk(text, offsets[()], (), offsets)
    return offsets


_SPACE = re.compile(r"[ \t\n\r]*")
_DECODER = json.JSONDecoder()


def _skip_space(text: str, index: int) -> int:
    return _SPACE.match(text, index).end()


def _walk(text: str, index: int, path: tuple, offsets: dict) -> int:
    """Record the offsets below the value at `index`; return the index after it."""
    if text[index] == "{":
        return _walk_object(text, index, path, offsets)
    if text[index] == "[":
        return _walk_array(text, index, path, offsets)
    return _DECODER.raw_decode(text, index)[1]


def _walk_object(text: str, index: int, path: tuple, offsets: dict) -> int:
    index = _skip_space(text, index + 1)
    if text[index] == "}":
        return index + 1
    while True:
        key_offset = index
        key, index = scanstring(text, index + 1)
        if path + (key,) in offsets:
            raise _Located(key_offset, f"key {key!r} appears twice")
        offsets[path + (key,)] = key_offset
        index = _skip_space(text, _skip_space(text, index) + 1)  # past the ':'
        index = _skip_space(text, _walk(text, index, path + (key,), offsets))
        if text[index] == "}":
            return index + 1
        index = _skip_space(text, index + 1)  # past the ','


def _walk_array(text: str, index: int, path: tuple, offsets: dict) -> int:
    index = _skip_space(text, index + 1)
    if text[index] == "]":
        return index + 1
    position = 0
    while True:
        offsets[path + (position,)] = index
        index = _skip_space(text, _walk(text, index, path + (position,), offsets))
        if text[index] == "]":
            return index + 1
        index = _skip_space(text, index + 1)
        position += 1


def _memory_from(document, places: dict) -> ObjectMemory:
    """The ObjectMemory of a parsed document; _Located for any schema error."""
    if not isinstance(document, dict):
        raise _Located(
            places[()], f"a memory file holds a JSON object, not {type(document).__name__}"
        )
    _check_keys(document, (), places, required=("format", "version", "kinds"), allowed=_TOP_KEYS)
    _check_header(document, places)
    kinds = document["kinds"]
    if not isinstance(kinds, dict) or not kinds:
        raise _Located(
            places[("kinds",)],
            "'kinds' must be a non-empty object of kind name -> {\"affordances\": [...]}",
        )
    affordances, descriptions = {}, {}
    for name, entry in kinds.items():
        affordances[name], text = _kind_entry(name, entry, places)
        if text is not None:
            descriptions[name] = text
    return ObjectMemory(affordances, descriptions)


def _check_keys(mapping: dict, path: tuple, places: dict, *, required, allowed, owner: str = ""):
    missing = [key for key in required if key not in mapping]
    if missing:
        raise _Located(places[path], f"{owner}missing {', '.join(map(repr, missing))}")
    for key in mapping:
        if key not in allowed:
            raise _Located(
                places[path + (key,)], f"{owner}unknown key {key!r} (allowed: {', '.join(allowed)})"
            )


def _check_header(document: dict, places: dict):
    if document["format"] != FORMAT:
        raise _Located(
            places[("format",)],
            f"format is {document['format']!r}, not {FORMAT!r}: not a memory file",
        )
    version = document["version"]
    # bool is an int in Python, and `true` is no version number.
    if isinstance(version, bool) or not isinstance(version, int):
        raise _Located(places[("version",)], f"version must be an integer, got {version!r}")
    if version != VERSION:
        newer = " (written by a newer affordpcl)" if version > VERSION else ""
        raise _Located(
            places[("version",)],
            f"version {version} is not supported{newer}; this affordpcl reads version {VERSION}",
        )
    if not isinstance(document.get("description", ""), str):
        raise _Located(places[("description",)], "description must be a string")


def _kind_entry(name: str, entry, places: dict) -> tuple:
    """(affordance frozenset, description or None) of one kind; _Located if malformed."""
    path = ("kinds", name)
    if not _KIND_NAME.match(name):
        raise _Located(
            places[path],
            f"bad kind name {name!r}: use lower-case letters, "
            f"digits, '_' and '-', starting with a letter",
        )
    if not isinstance(entry, dict):
        raise _Located(
            places[path],
            f'kind {name!r}: expected an object {{"affordances": [...]}}, got {entry!r}',
        )
    _check_keys(
        entry, path, places, required=("affordances",), allowed=_KIND_KEYS, owner=f"kind {name!r}: "
    )
    names = entry["affordances"]
    where = places[path + ("affordances",)]
    if not isinstance(names, list) or not names:
        raise _Located(where, f"kind {name!r}: affordances must be a non-empty list of names")
    for position, label in enumerate(names):
        if label not in AFFORDANCES:
            raise _Located(
                places[path + ("affordances", position)],
                f"kind {name!r}: unknown affordance {label!r} (valid: {', '.join(AFFORDANCES)})",
            )
        if label in names[:position]:
            raise _Located(
                places[path + ("affordances", position)],
                f"kind {name!r}: affordance {label!r} listed twice",
            )
    text = entry.get("description")
    if text is not None and not isinstance(text, str):
        raise _Located(
            places[path + ("description",)], f"kind {name!r}: description must be a string"
        )
    return frozenset(names), text


@functools.lru_cache(maxsize=1)
def builtin_memory() -> ObjectMemory:
    """The package's memory of kitchen kinds (``data/memory.json``).

    Labels follow the shared corpus's rules (module docstring); drop_null is
    left out as it depends on material. Cached: the memory is immutable.
    """
    return load_memory(BUILTIN_PATH)
