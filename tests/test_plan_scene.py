"""Task plans in perceived scenes: the planner asks the replacement for what a plan needs.

The demo scene (a mug among toys, no bowl) is rendered by the simulator, whose per-pixel body
ids say which segment is which object; the model is the built-in one, trained once per module
into a temporary cache (and given to the CLI by patching `builtin_model`).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from affordpcl import save_cloud
from affordpcl.cli import main
from affordpcl.planning import (
    MISSING,
    NO_REPLACEMENT,
    SOLVED,
    UNSOLVABLE,
    Task,
    kitchen_domain,
    plan_in_scene,
    replan_with_replacement,
    role_needs,
)

CUBE = {"cube": "cube"}


def _iou(indices, truth) -> float:
    overlap = np.intersect1d(indices, truth).size
    return overlap / (len(indices) + len(truth) - overlap)


def _strict(payload) -> dict:
    """The payload through strict JSON (no NaN or infinity), back as data."""
    return json.loads(json.dumps(payload, allow_nan=False))


# --------------------------------------------------------------------------- library


def test_the_mug_stands_in_for_the_missing_bowl(builtin, demo_scene):
    cloud, masks = demo_scene
    plan = plan_in_scene("cube-into-bowl", cloud, model=builtin, known=CUBE)
    assert plan.status == SOLVED and plan.reason == ""
    # The plan asked only for what its actions need of the container, not memory's bowl.
    assert plan.needs == {"container": ("drop_into",)}
    assert plan.replacement.needs == ("drop_into",)
    container = plan.stand_in("container")
    assert plan.result.bindings["container"] == container.name == f"object_{container.segment}"
    assert container.segment == plan.replacement.chosen
    assert _iou(container.indices, masks["mug"]) >= 0.95  # measured 0.979
    assert container.affordances == ("drop_into",) and container.kind == "bowl"
    assert container.centroid.shape == container.extent.shape == (3,)
    assert np.allclose(
        container.centroid, cloud.flat_points()[container.indices].mean(axis=0), atol=0.02
    )
    assert [step.arguments[-1] for step in plan.steps][-1] == container.name
    assert plan.objects["cube"].known and plan.objects["cube"].segment is None
    data = _strict(plan.to_json())
    assert data["status"] == SOLVED and data["plan"] == [str(s) for s in plan.steps]
    assert data["replacement"]["container"]["stand_in"] == container.name
    assert data["objects"][container.name]["segment"] == container.segment


def test_nothing_cuts_so_there_is_no_plan_and_the_reason_says_why(builtin, demo_scene):
    cloud, _ = demo_scene
    plan = plan_in_scene("cut-cucumber", cloud, model=builtin)
    assert plan.status == NO_REPLACEMENT and not plan.steps
    assert "cut_with" in plan.needs["tool"] and "knife" in plan.reason
    assert "does not afford cut_with" in plan.reason
    # One find_replacements call, for the first role; none accepted, nothing grounded.
    assert list(plan.replacements) == ["tool"] and plan.replacement.chosen is None
    assert plan.objects == {} and "tool" not in plan.result.bindings
    assert _strict(plan.to_json())["replacement"]["tool"]["stand_in"] is None


def test_one_segment_never_fills_two_roles(builtin, demo_scene):
    cloud, _ = demo_scene
    plan = plan_in_scene("pour-into-bowl", cloud, model=builtin)
    source = plan.stand_in("source")
    assert source is not None and set(source.affordances) == {"pick_null", "pour_from"}
    # The mug, the only container, already pours: the bowl's role has no free candidate.
    assert plan.status == NO_REPLACEMENT and "already stand in" in plan.reason
    assert plan.replacements["target"].chosen == source.segment


def test_a_named_object_must_be_known_and_is_never_looked_for(demo_scene):
    cloud, _ = demo_scene
    plan = plan_in_scene("cube-into-bowl", cloud, model="no such model")
    assert plan.status == MISSING and "known" in plan.reason and plan.replacements == {}


def test_a_known_object_of_the_expected_kind_fills_its_role(demo_scene):
    cloud, _ = demo_scene
    plan = plan_in_scene(
        "cube-into-bowl", cloud, model="no such model", known={**CUBE, "bowl_1": "bowl"}
    )
    assert plan.status == SOLVED and plan.replacements == {}
    assert plan.objects["bowl_1"].role == "container"


def test_known_objects_and_options_are_checked(demo_scene):
    cloud, _ = demo_scene
    with pytest.raises(ValueError, match="object_<k>"):
        plan_in_scene("cube-into-bowl", cloud, known={**CUBE, "object_3": "bowl"})
    with pytest.raises(ValueError, match="unknown replace options"):
        plan_in_scene("cube-into-bowl", cloud, known=CUBE, replace_options={"needs": "x"})
    with pytest.raises(ValueError, match="unknown task"):
        plan_in_scene("juggle", cloud)


def test_needs_come_from_the_plans_preconditions():
    assert role_needs("cube-into-bowl", {}, None) is None  # the cube is not there
    assert role_needs("stir-pot", {}) == {
        "tool": {"pick_null", "stir_with"},
        "container": {"stir_null"},
    }
    assert role_needs("pour-into-bowl", {"jug": "pitcher"}) == {"target": {"pour_into"}}
    assert role_needs("pour-into-bowl", {"jug": "pitcher", "b": "bowl"}) == {}
    domain = kitchen_domain()
    assert domain.affordances_needed("drop-into") == ({"drop_null"}, {"drop_into"})
    with pytest.raises(ValueError, match="no action"):
        domain.affordances_needed("juggle")


def test_a_task_no_replacement_can_help_is_unsolvable_without_looking(demo_scene):
    cloud, _ = demo_scene
    # The cube here can only be placed, so it can be put into nothing.
    plan = plan_in_scene(
        "cube-into-bowl", cloud, model="no such model", known={"cube": {"place_null"}}
    )
    assert plan.status == UNSOLVABLE and "no replacement can help" in plan.reason
    assert plan.replacements == {}


def test_replan_asks_for_the_given_needs():
    task = Task(
        "t", "drop a cube into a bowl", goal=["(in cube ?c)"], roles={"c": "bowl"}, objects=["cube"]
    )
    asked = []

    def replace(needed):
        asked.append(needed)
        return {"chosen": "plate", "accepted": needed}

    result = replan_with_replacement(
        task,
        {"cube": {"pick_null", "drop_null"}, "plate": {"drop_into"}},
        replace,
        needs={"c": ["drop_into"]},
    )
    assert result.status == SOLVED and asked == [{"drop_into"}]
    assert result.replacements[0].needed == {"drop_into"}
    with pytest.raises(ValueError, match="role"):
        replan_with_replacement(task, {"cube": {"pick_null"}}, replace, needs={"x": ["drop_into"]})


# --------------------------------------------------------------------------- CLI


def test_plan_verb_in_a_simulated_kitchen(cli_builtin, tmp_path, capsys):
    path = tmp_path / "plan.json"
    assert (
        main(
            [
                "plan",
                "--task",
                "cube-into-bowl",
                "--simulate",
                "0",
                "--json",
                str(path),
                "--no-progress",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "bowl left out" in out and "status: " in out and "rank" in out
    data = json.loads(path.read_text())
    assert _strict(data) == data
    assert {"task", "status", "plan", "replacement", "objects"} <= set(data)
    assert data["task"] == "cube-into-bowl" and data["scene"]["source"] == "simulate"
    assert "bowl" not in [o["category"] for o in data["scene"]["objects"]]
    if data["status"] == SOLVED:
        stand_in = data["replacement"]["container"]["stand_in"]
        assert data["plan"][-1].endswith(f" cube {stand_in})") and stand_in in data["objects"]
    else:
        assert data["status"] == NO_REPLACEMENT and data["reason"]


def test_plan_verb_on_a_cloud_file(cli_builtin, demo_scene, tmp_path, capsys):
    cloud, _ = demo_scene
    save_cloud(tmp_path / "demo.npz", cloud)
    path = tmp_path / "plan.json"
    assert (
        main(
            [
                "plan",
                "--task",
                "cut-cucumber",
                "--scene",
                str(tmp_path / "demo.npz"),
                "--json",
                str(path),
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "status: no-replacement" in out and "decision: no replacement for the knife" in out
    assert json.loads(path.read_text())["status"] == NO_REPLACEMENT


def test_plan_verb_refuses_an_unknown_task_in_one_line(capsys):
    assert main(["plan", "--task", "juggle", "--simulate", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "juggle" in err and "cube-into-bowl" in err
