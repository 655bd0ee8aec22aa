"""Test views as predict sees objects: kitchen scenes of several objects, the default pipeline,
the segment with the best IoU scored."""

from __future__ import annotations

import numpy as np
import pytest

from affordpcl.corpus import builtin_corpus, corpus_views
from affordpcl.corpus.views import ViewParams
from affordpcl.evaluate.kitchen_views import kitchen_views


@pytest.fixture(scope="module")
def corpus():
    return builtin_corpus(seed=7, objects_per_family=1)


def _id(corpus, category):
    return next(o.id for o in corpus if o.category == category)


def test_a_box_among_four_others_is_found_whole_and_the_same_seed_gives_the_same_points(corpus):
    box = _id(corpus, "box")
    clouds, ious, placed = kitchen_views(corpus, box, [11, 12])
    assert placed == 2
    assert min(ious) > 0.9  # a box standing apart is one segment of its own
    assert all(len(c) > 300 for c in clouds)
    again, _, _ = kitchen_views(corpus, box, [11])
    assert again[0].tobytes() == clouds[0].tobytes()


def test_the_views_are_the_scored_segments_descriptors(corpus):
    from affordpcl.corpus.views import _object_seed, _view_seeds
    from affordpcl.perception import describe_as

    kinds = ("box", "mug", "pot", "bottle", "apple")
    objects = [next(o for o in corpus if o.category == kind) for kind in kinds]
    views = corpus_views(objects, params=ViewParams(n_views=1), mode="kitchen", seed=3)
    assert views.meta["left_out"] == [] and views.meta["unseen"] == {}
    assert sorted(views.groups) == sorted(o.id for o in objects)  # one view each
    mug = _id(objects, "mug")
    seeds = _view_seeds(_object_seed(3, mug), 1)
    clouds, _, _ = kitchen_views(objects, mug, seeds)
    expected = describe_as(clouds[0], views.meta["descriptor"], seed=int(seeds[0]))
    np.testing.assert_allclose(views.X[views.groups == mug][0], expected, rtol=1e-6)


def test_a_miniature_is_left_out_with_a_warning(corpus):
    from dataclasses import replace

    objects = list(corpus)[:4]
    mini = replace(objects[0], metric_scale=False)
    with pytest.warns(RuntimeWarning, match="fit no kitchen scene"):
        views = corpus_views(
            [mini, *objects[1:]], params=ViewParams(n_views=1), mode="kitchen", progress=False
        )
    assert views.meta["left_out"] == [mini.id]
    assert mini.id not in set(views.groups) and mini.id not in views.meta["unseen"]
