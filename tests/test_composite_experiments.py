"""Paper 2's composite-object experiments (docs/algorithms.md section 14.4): acquisition,
maintenance, loss.

Two data sources, kept apart:
* ``standin_log`` (tests/bayes_networks.py): logs simulated from the stand-in
  of docs/algorithms.md section 14.4, for the learner's own checks; always run.
* ``affordpcl.robot.explore``: the pybullet robot harness. A small seeded run
  is in the default suite; the full reproduction (50
  interactions per object) is marked slow.
"""

import numpy as np
import pytest

from affordpcl.bayes import composite_report
from affordpcl.robot import explore
from bayes_networks import standin_log

#: P2 Figs. 5 and 4, the parents of distance, written here rather than read from the package.
EXPECTED_PARENTS = {
    "acquisition": {"action", "objectBottom", "objectTop"},
    "maintenance": {"action", "objectBottom"},
    "loss": {"action", "objectBottom"},
}
#: P2 4.2, mean poke distances (cm).
PAPER_DISTANCES_CM = {
    ("cart", "none"): 45.0,
    ("blockLoad", "none"): 9.0,
    ("cart", "blockLoad"): 28.4,
    ("blockLoad", "cart"): 3.8,
}


def _check_experiment(report, experiment):
    assert report.distance_parents() == EXPECTED_PARENTS[experiment]
    if experiment != "acquisition":
        # objectTop never varies in training: isolated, so the top's affordance is lost ...
        assert not [e for e in report.structure.edges if "objectTop" in e]
        with_top = report.network.query(
            "distance", {"action": "poke", "objectBottom": "cart", "objectTop": "blockLoad"}
        )
        without = report.network.query("distance", {"action": "poke", "objectBottom": "cart"})
        # ... and P(distance | poke, cart, blockLoad) = P(distance | poke, cart) exactly
        # (d-separation)
        assert with_top.mean() == pytest.approx(without.mean(), rel=1e-12)
        assert with_top.sd() == pytest.approx(without.sd(), rel=1e-12)
    rows = {(r.bottom, r.top): r for r in report.rows}
    for row in rows.values():
        if row.trained and row.n_observed >= 5:  # on trained objects prediction = observed mean
            assert row.predicted_mean == pytest.approx(row.observed_mean, abs=0.5)
    return rows


@pytest.mark.parametrize("experiment", ["acquisition", "maintenance", "loss"])
def test_standin_experiments_give_the_expected_structures(experiment):
    report = composite_report(standin_log(experiment, 50, seed=0))
    rows = _check_experiment(report, experiment)
    if experiment == "maintenance":
        # the bottom's affordance (movable) is maintained, its magnitude overestimated as in P2
        composite = rows[("cart", "blockLoad")]
        assert composite.predicted_mean == pytest.approx(rows[("cart", "none")].predicted_mean)
        assert composite.predicted_mean > composite.observed_mean > 20.0
    if experiment == "loss":
        assert rows[("blockLoad", "cart")].predicted_mean == pytest.approx(
            rows[("blockLoad", "none")].predicted_mean
        )
    assert np.isfinite([r.predicted_sd for r in rows.values()]).all()


def test_perceptual_features_join_as_clg_children_of_the_object():
    report = composite_report(standin_log("acquisition", 50, seed=1), features=("height",))
    assert "height" in report.structure.nodes
    assert not [e for e in report.structure.edges if e[0] == "height" and e[1] != "distance"]
    assert {"action", "objectBottom"} <= report.distance_parents()


def test_simulated_maintenance_small_run():
    # 16 seeded interactions (about 15 s): training rows of the atomic cart and blockLoad only
    log = explore("maintenance", 16, seed=0, progress=False)
    report = composite_report(log)
    assert report.distance_parents() == EXPECTED_PARENTS["maintenance"]
    assert not [e for e in report.structure.edges if "objectTop" in e]
    rows = {(r.bottom, r.top): r for r in report.rows}
    assert rows[("cart", "blockLoad")].predicted_mean == pytest.approx(
        rows[("cart", "none")].predicted_mean
    )
    assert rows[("cart", "none")].predicted_mean > rows[("blockLoad", "none")].predicted_mean


@pytest.mark.slow
@pytest.mark.parametrize("experiment", ["acquisition", "maintenance", "loss"])
def test_simulated_experiment_full(experiment):
    # 50 interactions per training object (P2), plus the harness's 20 % validation composites
    rows_per_run = {"acquisition": 3 * 50, "maintenance": 125, "loss": 125}
    log = explore(experiment, rows_per_run[experiment], seed=0, progress=False)
    report = composite_report(log)
    print(f"\n{experiment}\n{report.format()}")
    rows = _check_experiment(report, experiment)
    poked = {k: r for k, r in rows.items() if r.n_observed}
    if experiment != "acquisition":
        # cart at the bottom travels further than blockLoad at the bottom, predicted and observed
        cart_bottom = [r for (b, t), r in poked.items() if b == "cart"]
        load_bottom = [r for (b, t), r in poked.items() if b == "blockLoad"]
        assert min(r.predicted_mean for r in cart_bottom) > max(
            r.predicted_mean for r in load_bottom
        )
        assert min(r.observed_mean for r in cart_bottom) > max(r.observed_mean for r in load_bottom)
        _check_paper2_comparison(experiment, rows)


#: P2 4.2: the never-trained composite, (bottom, top), and its bottom alone.
COMPOSITE = {"maintenance": ("cart", "blockLoad"), "loss": ("blockLoad", "cart")}
#: benchmarks/README.md, "Composite-object experiments", seed 0: predicted and observed cm.
MEASURED_CM = {"maintenance": (39.1, 23.9), "loss": (8.3, 5.5)}


def _check_paper2_comparison(experiment, rows):
    """P2's comparison of the composite (45 predicted from the cart against 28.4 cm observed;
    9 from the blockLoad against 3.8): the prediction is the bottom's own observed distance,
    and it overestimates the composite's. The harness's numbers (benchmarks/README.md) within
    1.5 cm; the ratio observed / predicted near P2's for maintenance (0.61 against 0.63);
    for loss P2 measured 0.42, the harness 0.66: only the overestimate is asserted."""
    bottom, top = COMPOSITE[experiment]
    composite, alone = rows[(bottom, top)], rows[(bottom, "none")]
    assert not composite.trained and composite.n_observed >= 10
    assert composite.predicted_mean == pytest.approx(alone.observed_mean, abs=0.5)
    predicted, observed = MEASURED_CM[experiment]
    assert composite.predicted_mean == pytest.approx(predicted, abs=1.5)
    assert composite.observed_mean == pytest.approx(observed, abs=1.5)
    ratio = composite.observed_mean / composite.predicted_mean
    paper = PAPER_DISTANCES_CM[(bottom, top)] / PAPER_DISTANCES_CM[(bottom, "none")]
    if experiment == "maintenance":
        assert ratio == pytest.approx(paper, abs=0.1)
    assert ratio < 0.8  # the network overestimates the composite, as in P2
