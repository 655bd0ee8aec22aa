"""Parallel steps on a Dask cluster give the numbers they give on this machine, byte for byte.

The cluster is a LocalCluster of 2 worker processes started here; the steps are the views of a
corpus, paper 1's train/test protocol and the replacement evaluation.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from joblib import delayed

from affordpcl import parallel
from affordpcl.parallel import SCHEDULER_ENV, on_cluster, run_tasks, scheduler_address

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as local:
        yield local.scheduler_address


def _both(cluster, step):
    """step() here, and step() on the cluster."""
    here = step()
    with on_cluster(cluster):
        there = step()
    return here, there


def test_the_innermost_cluster_then_the_environment_decide_where(monkeypatch):
    monkeypatch.delenv(SCHEDULER_ENV, raising=False)
    assert scheduler_address() is None
    monkeypatch.setenv(SCHEDULER_ENV, " tcp://a:8786 ")
    assert scheduler_address() == "tcp://a:8786"
    with on_cluster("tcp://b:8786"):
        assert scheduler_address() == "tcp://b:8786"
        with on_cluster(None):  # None leaves it where it was
            assert scheduler_address() == "tcp://b:8786"
    assert scheduler_address() == "tcp://a:8786"


@pytest.mark.parametrize("bad", ["", "  ", 8786])
def test_a_bad_address_is_refused(bad):
    with pytest.raises(ValueError, match="scheduler address"), on_cluster(bad):
        pass


def _draw(seed):
    return np.random.default_rng(seed).normal(size=1000) @ np.linspace(0, 1, 1000)


def test_tasks_come_back_in_their_order(cluster):
    here, there = _both(
        cluster, lambda: run_tasks([delayed(_draw)(s) for s in range(12)], total=12)
    )
    assert here == there == [_draw(s) for s in range(12)]


def test_corpus_views_are_the_same_bytes(cluster):
    from affordpcl.corpus import builtin_corpus, corpus_views
    from affordpcl.corpus.views import ViewParams

    objects = list(builtin_corpus(seed=0, objects_per_family=1))[:4]
    params = ViewParams(n_views=3)

    def views():
        return corpus_views(objects, params=params, seed=5, cache_dir=False, progress=False)

    here, there = _both(cluster, views)
    assert here.X.shape[0] == 12 and here.X.tobytes() == there.X.tobytes()
    assert here.Y.tobytes() == there.Y.tobytes()
    assert list(here.groups) == list(there.groups)


def test_train_test_gives_the_same_json(cluster):
    from affordpcl.evaluate import train_test
    from affordpcl.learn import JointSVM

    rng = np.random.default_rng(0)
    labels = np.array([[1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 1, 1, 1, 1, 1, 0, 1, 1]])
    shapes = np.array([np.r_[np.ones(24), np.zeros(24)], np.r_[np.zeros(24), np.ones(24)]])

    def view_set(offset):
        from affordpcl.corpus.view_set import ViewSet

        family = np.repeat([0, 1], 24)
        X = shapes[family] + rng.uniform(0, 0.5, (48, 48))
        groups = np.array([f"{offset}{f}_{k % 4}" for k, f in enumerate(family)])
        categories = np.array([("bowl", "knife")[f] for f in family])
        X = X / X.sum(axis=1, keepdims=True)
        return ViewSet(X, labels[family].astype(np.uint8), groups, categories)

    train, test = view_set("a"), view_set("b")

    def run():
        result = train_test(
            train, test, estimator=JointSVM(), runs=4, per_affordance=10, progress=False
        )
        return json.dumps(result.to_json(), sort_keys=True)

    here, there = _both(cluster, run)
    assert here == there


def test_an_unreachable_scheduler_is_named(monkeypatch):
    monkeypatch.setattr(parallel, "CONNECT_TIMEOUT", 1)
    with (
        pytest.raises(OSError, match=r"no Dask scheduler answers at tcp://127\.0\.0\.1:9"),
        on_cluster("tcp://127.0.0.1:9"),
    ):
        run_tasks([delayed(_draw)(0)], total=1)


def test_a_model_selection_grid_picks_the_same_on_the_cluster(cluster):
    from affordpcl.learn.selection import select_model

    rng = np.random.default_rng(1)
    family = np.repeat([0, 1, 2], 12)
    X = np.eye(3)[family].repeat(8, axis=1) + rng.uniform(0, 0.4, (36, 24))
    Y = np.array(
        [
            [1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0],
            [0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0],
            [0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0],
        ],
        dtype=np.uint8,
    )[family]
    groups = np.array([f"o{f}_{k % 3}" for k, f in enumerate(family)])
    grid = {"degree": [1, 5], "nu": [0.2, 0.5]}

    def search():
        found = select_model(X, Y, groups, param_grid=grid, n_splits=3, progress=False)
        return found.best_params_, found.cv_results_["mean_test_score"].tobytes()

    here, there = _both(cluster, search)
    assert here == there


def test_a_random_exploration_logs_the_same_rows_in_parallel_work_cells(cluster, monkeypatch):
    import importlib

    from affordpcl.robot import explore

    monkeypatch.setattr(importlib.import_module("affordpcl.robot.explore"), "CHUNK", 2)

    def log(**options):
        return explore("objects", 4, seed=4, progress=False, **options).to_csv(index=False)

    here, there = _both(cluster, log)  # one work cell here; two tasks of 2 there
    assert here == there
    assert log(n_jobs=2) == here
