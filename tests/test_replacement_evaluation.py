"""The replacement evaluation: seeded kitchen scenes judged by the simulator's ground truth."""

from __future__ import annotations

import json

import pytest

from affordpcl.cli import main
from affordpcl.evaluate.replacement import NEEDS, evaluate_replacement

CONTAINER = NEEDS[0]


@pytest.fixture(scope="module")
def corpus():
    """Built-in objects the built-in model never saw (another seed than its own)."""
    from affordpcl.corpus import builtin_corpus

    return builtin_corpus(seed=7, objects_per_family=1)


def _evaluate(corpus, model):
    """4 scenes of the container need, every other one without a valid object."""
    return evaluate_replacement(
        corpus, model=model, needs=(CONTAINER,), scenes=4, seed=3, no_valid_every=2, progress=False
    )


@pytest.fixture(scope="module")
def evaluation(corpus, builtin):
    return _evaluate(corpus, builtin)


def test_every_other_scene_has_no_valid_object_and_the_others_one_at_least(evaluation, corpus):
    scenes = evaluation.of("container")
    assert [bool(o.valid) for o in scenes] == [True, False, True, False]
    category = {o.id: o.category for o in corpus}
    for outcome in scenes:
        assert "bowl" not in {category[i] for i in outcome.objects}  # the expected kind
        assert set(outcome.valid) <= set(outcome.objects)


def test_the_numbers_follow_from_the_outcomes(evaluation):
    metrics = evaluation.metrics("container")
    scenes = evaluation.of("container")
    with_valid = [o for o in scenes if o.valid]
    assert metrics["top1_valid"] == pytest.approx(
        sum(o.chosen_valid for o in with_valid) / len(with_valid)
    )
    assert metrics["no_choice_correct"] == pytest.approx(
        sum(o.chosen is None for o in scenes if not o.valid) / 2
    )
    accepted = [v for o in scenes for (_, _, a, v) in o.candidates if a]
    assert metrics["accept_precision"] == (
        None if not accepted else pytest.approx(sum(accepted) / len(accepted))
    )
    assert metrics["execution_success"] is None  # not executed
    assert metrics["n_scenes"] == 4 and metrics["n_no_valid_scenes"] == 2


def test_a_chosen_object_is_valid_by_its_true_labels(evaluation):
    for outcome in evaluation.of("container"):
        if outcome.chosen:
            assert outcome.chosen_valid == (outcome.chosen in outcome.valid)


def test_json_is_strict_and_the_same_seed_gives_the_same_numbers(evaluation, corpus, builtin):
    payload = json.loads(json.dumps(evaluation.to_json(), allow_nan=False))
    assert set(payload["needs"]) == {"container"}
    assert set(payload["needs"]["container"]) >= {
        "top1_valid",
        "accept_precision",
        "accept_recall",
        "no_choice_correct",
        "execution_success",
    }
    again = _evaluate(corpus, builtin)
    assert again.to_json()["scenes"] == payload["scenes"]


def test_the_verb_refuses_a_missing_corpus_in_one_line(tmp_path, capsys):
    assert main(["evaluate-replacement", "--test-corpus", str(tmp_path / "none")]) == 2
    error = capsys.readouterr().err.strip()
    assert "\n" not in error and "none" in error
    assert main(["evaluate-replacement", "--test-corpus", str(tmp_path), "--scenes", "0"]) == 2


def test_stirrer_scenes_hold_something_to_stir_in_and_their_choices_are_executed(corpus, builtin):
    stirrer = next(n for n in NEEDS if n.name == "stirrer")
    evaluation = evaluate_replacement(
        corpus,
        model=builtin,
        needs=(stirrer,),
        scenes=2,
        seed=3,
        no_valid_every=2,
        execute=True,
        progress=False,
    )
    from affordpcl.corpus import AFFORDANCES

    labels = {o.id: {a for a, on in zip(AFFORDANCES, o.affordances) if on} for o in corpus}
    with_tool, without = evaluation.of("stirrer")
    for outcome in (with_tool, without):
        # One object to stir in, which is no stirrer itself.
        assert any(
            "stir_null" in labels[i] and "stir_with" not in labels[i] for i in outcome.objects
        )
        assert (outcome.executed is None) == (outcome.chosen is None)
    assert with_tool.valid and not without.valid
    assert not any("stir_with" in labels[i] for i in without.objects)
