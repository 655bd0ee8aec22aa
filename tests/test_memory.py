"""The memory of known objects: built-in labels, the file format, strict reading, extension."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from affordpcl.corpus.affordances import AFFORDANCES
from affordpcl.corpus.procedural.builtin import BUILTIN_FAMILIES
from affordpcl.corpus.procedural.labels import KIND_AFFORDANCES, PICK_PLACE
from affordpcl.memory import (
    BUILTIN_PATH,
    MAX_BYTES,
    ObjectMemory,
    builtin_memory,
    dumps_memory,
    load_memory,
)

SHARED_CORPUS = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "objects"

#: Kinds the brief asks for, all present in the shared or the procedural corpus.
KITCHEN_KINDS = (
    "bowl",
    "cup",
    "mug",
    "pitcher",
    "plate",
    "knife",
    "spoon",
    "ladle",
    "spatula",
    "bottle",
    "pot",
    "pan",
    "wok",
    "fork",
)


@pytest.fixture(scope="module")
def shared_labels():
    labels = SHARED_CORPUS / "labels.json"
    if not labels.is_file():
        pytest.skip(f"shared corpus labels not found at {labels}")
    return json.loads(labels.read_text())


# --------------------------------------------------------------------------- built-in


def test_builtin_memory_has_the_kitchen_kinds():
    memory = builtin_memory()
    assert set(KITCHEN_KINDS) <= set(memory.kind_names)
    assert memory is builtin_memory()  # cached: it is immutable


def test_builtin_memory_is_package_data():
    package = Path(__import__("affordpcl").__file__).resolve().parent
    assert BUILTIN_PATH.is_file() and package in BUILTIN_PATH.parents
    assert load_memory(BUILTIN_PATH) == builtin_memory()


def test_builtin_kinds_agree_with_the_shared_corpus(shared_labels):
    """Every shared object of a built-in kind has the kind's labels, up to drop_null.

    drop_null follows the object's material (fragile or not), so memory, which
    speaks of kinds, leaves it out; everything else must match exactly.
    """
    memory = builtin_memory()
    checked = set()
    for object_id, entry in sorted(shared_labels.items()):
        kind = entry["category"]
        if kind not in memory:
            continue
        labels = set(entry["affordances"]) - {"drop_null"}
        assert labels == set(memory.needs_of(kind)), (object_id, kind)
        checked.add(kind)
    # The shared corpus has objects of most kitchen kinds: the test is not vacuous.
    assert {
        "bowl",
        "cup",
        "mug",
        "pitcher",
        "plate",
        "knife",
        "spoon",
        "fork",
        "bottle",
        "pot",
        "pan",
    } <= checked


def test_builtin_kinds_agree_with_the_procedural_rules():
    memory = builtin_memory()
    for kind in memory.kind_names:
        family = BUILTIN_FAMILIES[kind]  # every built-in kind is a generated family
        expected = set(KIND_AFFORDANCES[family.kind]) | set(PICK_PLACE)
        assert set(memory.needs_of(kind)) == expected, kind


def test_builtin_memory_leaves_drop_null_out():
    assert all("drop_null" not in names for names in builtin_memory().kinds.values())


# --------------------------------------------------------------------------- round trip


def test_round_trip(tmp_path):
    memory = builtin_memory().with_kinds(
        {"teapot": ["pour_from", "pour_into", "pick_null"]}, descriptions={"teapot": "pours tea"}
    )
    path = memory.save(tmp_path / "memory.json")
    again = load_memory(path)
    assert again == memory
    assert again.descriptions["teapot"] == "pours tea"
    assert again.to_dict() == memory.to_dict()
    assert json.loads(path.read_text()) == memory.to_dict()


def test_to_dict_lists_affordances_in_paper_order():
    entry = builtin_memory().to_dict()["kinds"]["cup"]
    assert entry["affordances"] == [a for a in AFFORDANCES if a in entry["affordances"]]


def test_memory_is_immutable():
    memory = builtin_memory()
    with pytest.raises(TypeError):
        memory.kinds["bowl"] = frozenset({"pick_null"})


# --------------------------------------------------------------------------- strict reading


def _good_lines() -> list:
    """A valid memory file's lines: kinds bowl (lines 6-9) and spoon (10-13)."""
    document = {
        "format": "affordpcl-memory",
        "version": 1,
        "description": "test",
        "kinds": {
            "bowl": {
                "affordances": ["pour_into", "drop_into", "stir_null"],
                "description": "a bowl",
            },
            "spoon": {"affordances": ["stir_with", "pick_null"], "description": "a spoon"},
        },
    }
    return dumps_memory(document).splitlines()


def _variant(line: int, old: str, new: str) -> str:
    lines = _good_lines()
    assert old in lines[line - 1], (old, lines[line - 1])
    lines[line - 1] = lines[line - 1].replace(old, new)
    return "\n".join(lines) + "\n"


def _without(text: str, first: int, last: int) -> str:
    """`text` without its lines first..last (1-based, inclusive)."""
    lines = text.splitlines()
    return "\n".join(lines[: first - 1] + lines[last:]) + "\n"


def test_good_lines_layout(tmp_path):
    lines = _good_lines()
    assert lines[6].strip().startswith('"affordances"') and '"spoon"' in lines[9]
    path = tmp_path / "good.json"
    path.write_text("\n".join(lines))
    assert load_memory(path).kind_names == ("bowl", "spoon")


MALFORMED = {
    "json syntax": (_variant(7, '"stir_null"', "'stir_null'"), 7, "not valid JSON"),
    "trailing data": ("\n".join(_good_lines()) + "\n{}\n", 16, "not valid JSON"),
    "not an object": ('\n["bowl"]\n', 2, "JSON object"),
    "wrong format": (_variant(2, "affordpcl-memory", "other-format"), 2, "not a memory file"),
    "newer version": (_variant(3, "1", "2"), 3, "version 2 is not supported"),
    "version as text": (_variant(3, "1", '"1"'), 3, "version must be an integer"),
    "version as bool": (_variant(3, "1", "true"), 3, "version must be an integer"),
    "unknown top key": (_variant(4, '"description"', '"comment"'), 4, "unknown key 'comment'"),
    "missing kinds": (
        '{\n  "format": "affordpcl-memory",\n  "version": 1\n}\n',
        1,
        "missing 'kinds'",
    ),
    "empty kinds": (
        '{"format": "affordpcl-memory",\n "version": 1,\n "kinds": {}}\n',
        3,
        "non-empty object",
    ),
    "kind not an object": (
        _without(_variant(10, "{", '["stir_with"]'), 11, 13),
        10,
        "expected an object",
    ),
    "unknown kind key": (
        _variant(12, '"description"', '"colour"'),
        12,
        "kind 'spoon': unknown key 'colour'",
    ),
    "missing affordances": (
        _variant(11, '"affordances"', '"afordances"'),
        10,
        "kind 'spoon': missing 'affordances'",
    ),
    "unknown affordance": (
        _variant(11, '"pick_null"', '"lift_null"'),
        11,
        "unknown affordance 'lift_null'",
    ),
    "repeated affordance": (_variant(11, '"pick_null"', '"stir_with"'), 11, "listed twice"),
    "empty affordances": (_variant(11, '["stir_with", "pick_null"]', "[]"), 11, "non-empty"),
    "affordances not a list": (
        _variant(11, '["stir_with", "pick_null"]', '"stir_with"'),
        11,
        "non-empty list",
    ),
    "repeated kind": (_variant(10, '"spoon"', '"bowl"'), 10, "key 'bowl' appears twice"),
    "bad kind name": (_variant(10, '"spoon"', '"Spoon"'), 10, "bad kind name 'Spoon'"),
    "description not text": (_variant(12, '"a spoon"', "3"), 12, "description must be"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_file_is_refused_with_its_line(tmp_path, case):
    text, line, message = MALFORMED[case]
    path = tmp_path / "memory.json"
    path.write_text(text)
    with pytest.raises(ValueError) as error:
        load_memory(path)
    assert str(path) in str(error.value)
    assert f"line {line}" in str(error.value), str(error.value)
    assert message in str(error.value)


def test_unknown_affordance_message_lists_the_valid_ones(tmp_path):
    path = tmp_path / "memory.json"
    path.write_text(MALFORMED["unknown affordance"][0])
    with pytest.raises(ValueError, match="valid: " + ", ".join(AFFORDANCES)):
        load_memory(path)


def test_non_utf8_file_is_refused_with_its_line(tmp_path):
    path = tmp_path / "memory.json"
    path.write_bytes(
        "\n".join(_good_lines())
        .replace("a spoon", "a sp\udcffoon", 1)
        .encode("utf-8", "surrogateescape")
    )
    with pytest.raises(ValueError, match=r"line 12: not UTF-8"):
        load_memory(path)


def test_oversized_file_is_refused_before_parsing(tmp_path):
    path = tmp_path / "memory.json"
    # Not JSON at all: a parse would fail differently, so the size check came first.
    path.write_bytes(b"x" * (MAX_BYTES + 1))
    with pytest.raises(ValueError, match="larger than"):
        load_memory(path)


def test_deeply_nested_file_is_refused(tmp_path):
    """100,000 nested lists (200 kB) once escaped as a RecursionError traceback."""
    path = tmp_path / "memory.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ValueError, match="nested too deeply"):
        load_memory(path)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_memory(tmp_path / "absent.json")


# --------------------------------------------------------------------------- look-up, extension


def test_unknown_kind_lists_the_known_kinds():
    with pytest.raises(ValueError) as error:
        builtin_memory().needs_of("teapot")
    assert "teapot" in str(error.value)
    assert all(kind in str(error.value) for kind in builtin_memory().kind_names)


def test_user_extension_adds_kinds_and_leaves_the_original():
    memory = builtin_memory()
    extended = memory.with_kinds({"teapot": {"pour_from", "pick_null"}})
    assert extended.needs_of("teapot") == {"pour_from", "pick_null"}
    assert extended.needs_of("bowl") == memory.needs_of("bowl")
    assert "teapot" not in memory


def test_user_extension_refuses_a_silent_redefinition():
    memory = builtin_memory()
    with pytest.raises(ValueError, match="override=True"):
        memory.with_kinds({"bowl": ["drop_into"]})
    same = memory.with_kinds({"bowl": memory.needs_of("bowl")})  # no change: accepted
    assert same == memory
    changed = memory.with_kinds({"bowl": ["drop_into"]}, override=True)
    assert changed.needs_of("bowl") == {"drop_into"}
    assert "bowl" not in changed.descriptions  # the old description spoke of old labels


def test_user_extension_is_checked():
    with pytest.raises(ValueError, match="unknown affordances"):
        builtin_memory().with_kinds({"teapot": ["brew_with"]})
    with pytest.raises(ValueError, match="bad kind name"):
        builtin_memory().with_kinds({"Tea Pot": ["pour_from"]})
    with pytest.raises(ValueError, match="list of names"):
        builtin_memory().with_kinds({"teapot": "pour_from"})


def test_merge_a_user_file_into_the_builtin_memory(tmp_path):
    user = ObjectMemory({"teapot": ["pour_from", "pour_into"]}, {"teapot": "mine"})
    path = user.save(tmp_path / "user.json")
    merged = builtin_memory().merge(load_memory(path))
    assert merged.needs_of("teapot") == {"pour_from", "pour_into"}
    assert merged.descriptions["teapot"] == "mine"
    assert len(merged) == len(builtin_memory()) + 1
