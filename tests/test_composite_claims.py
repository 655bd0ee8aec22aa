"""The composite-object learner on logs where its claims could fail (docs/algorithms.md 14.4).

In the maintenance and loss logs objectTop is "none" in every training row, so "no objectTop
edge" holds whatever the learner does. Here objectTop varies in training, and each log is
generated with a known answer: the top is irrelevant, the top brakes the object, or only
the top matters. The expected parents are written in each case, not read from the package.
"""

from functools import cache

import numpy as np
import pandas as pd
import pytest

from affordpcl.bayes import composite_report

#: Poke distance (mean, sd in cm) of each (bottom, top) pair, per generated world.
WORLDS = {
    # The top rides along: the distance depends on the bottom only.
    "top_irrelevant": {
        ("cart", "none"): (40.0, 3.0),
        ("cart", "blockLoad"): (40.0, 3.0),
        ("wheel", "none"): (12.0, 2.0),
        ("wheel", "blockLoad"): (12.0, 2.0),
    },
    # The load brakes whatever it sits on: 15 cm less on the cart, 6 cm less on the wheel.
    "top_brakes": {
        ("cart", "none"): (40.0, 3.0),
        ("cart", "blockLoad"): (25.0, 3.0),
        ("wheel", "none"): (12.0, 2.0),
        ("wheel", "blockLoad"): (6.0, 2.0),
    },
    # Only the top matters (a bottom that does not roll either way).
    "top_only": {
        ("cart", "none"): (20.0, 3.0),
        ("cart", "blockLoad"): (8.0, 2.0),
        ("wheel", "none"): (20.0, 3.0),
        ("wheel", "blockLoad"): (8.0, 2.0),
    },
}
EXPECTED_PARENTS = {
    "top_irrelevant": {"action", "objectBottom"},
    "top_brakes": {"action", "objectBottom", "objectTop"},
    "top_only": {"action", "objectTop"},
}


def _log(world: str, n_per_pair: int = 60, seed: int = 0) -> pd.DataFrame:
    """A training log: n_per_pair rows of every (bottom, top) pair, half of them pokes (an
    exactly balanced design, so that bottom, top and action are independent in the data)."""
    rng = np.random.default_rng(seed)
    rows = []
    for (bottom, top), (mean, sd) in WORLDS[world].items():
        for k in range(n_per_pair):
            poke = k % 2 == 0
            distance = rng.normal(mean, sd) if poke else abs(rng.normal(0.0, 0.2))
            rows.append(
                {
                    "objectBottom": bottom,
                    "objectTop": top,
                    "action": "poke" if poke else "noAction",
                    "distance": max(distance, 0.0),
                }
            )
    return pd.DataFrame(rows)


@cache
def _report(world: str):
    return composite_report(_log(world))


@pytest.mark.parametrize("world", list(WORLDS))
def test_parents_of_distance_follow_the_world_that_generated_the_log(world):
    report = _report(world)
    assert report.distance_parents() == EXPECTED_PARENTS[world]
    # No edge between the two object variables: they are independent by design.
    assert ("objectBottom", "objectTop") not in report.structure.edges
    assert ("objectTop", "objectBottom") not in report.structure.edges


@pytest.mark.parametrize("world", list(WORLDS))
def test_predicted_poke_distances_are_the_generating_means(world):
    """E[distance | poke, bottom, top] within 4 standard errors of the generating mean for
    every pair; where a variable is not a parent the pooled mean is, so its pairs agree."""
    report = _report(world)
    rows = {(r.bottom, r.top): r for r in report.rows}
    for pair, (mean, sd) in WORLDS[world].items():
        n_pooled = 30 * (2 if world != "top_brakes" else 1)  # pokes behind the prediction
        assert rows[pair].predicted_mean == pytest.approx(mean, abs=4 * sd / np.sqrt(n_pooled))
        assert rows[pair].trained and rows[pair].n_observed == 30


def test_an_ignored_top_gives_the_bottoms_distance_exactly():
    """Where the top is irrelevant the network must say so: the composite's prediction is the
    bottom's, to the last digit (d-separation), while where it brakes they differ by ~15 cm."""
    for world, gap in (("top_irrelevant", 0.0), ("top_brakes", 15.0)):
        network = _report(world).network
        with_top = network.query(
            "distance", {"action": "poke", "objectBottom": "cart", "objectTop": "blockLoad"}
        )
        without = network.query(
            "distance", {"action": "poke", "objectBottom": "cart", "objectTop": "none"}
        )
        if gap == 0.0:
            assert with_top.mean() == pytest.approx(without.mean(), rel=1e-12)
        else:
            assert without.mean() - with_top.mean() == pytest.approx(gap, abs=2.5)


def test_a_short_simulated_acquisition_finds_the_acquired_affordance():
    """48 seeded interactions on the pybullet harness (about 25 s on the shared machine; with
    the package's own hill climbing 36 are too few, objectBottom is then missed, and 24 never
    poke the cart frame): the wheel, the cart frame and the cart (wheel under frame). The
    frame on top changes how far the wheel travels, so all three are parents of distance (P2
    Fig. 5)."""
    from affordpcl.robot import explore

    report = composite_report(explore("acquisition", 48, seed=0, progress=False))
    assert report.distance_parents() == {"action", "objectBottom", "objectTop"}
    rows = {(r.bottom, r.top): r for r in report.rows}
    wheel, cart = rows[("wheel", "none")], rows[("wheel", "cartFrame")]
    assert wheel.predicted_mean == pytest.approx(wheel.observed_mean, abs=1e-6)
    assert cart.predicted_mean == pytest.approx(cart.observed_mean, abs=1e-6)
    assert wheel.predicted_mean - cart.predicted_mean > 5.0  # measured 11.0
