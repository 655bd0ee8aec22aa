"""Reliability tables and the expected calibration error, on cases worked out by hand."""

import numpy as np
import pytest

from affordpcl.evaluate.calibration import reliability


def test_a_perfectly_calibrated_table_has_zero_error():
    # 4 pairs at 0.25 with 1 positive, 4 at 0.75 with 3: each bin's fraction is its confidence.
    confidences = np.r_[np.full(4, 0.25), np.full(4, 0.75)]
    truth = np.r_[1, 0, 0, 0, 1, 1, 1, 0]
    table = reliability(truth, confidences)
    assert table.ece == pytest.approx(0.0, abs=1e-12)
    assert table.counts[2] == 4 and table.counts[7] == 4
    assert table.fraction_positive[2] == pytest.approx(0.25)


def test_error_is_the_count_weighted_gap():
    # Bin [0.9, 1]: 4 pairs at 0.95, 1 positive -> gap 0.7; bin [0, 0.1): 6 pairs at 0, 3
    # positive -> gap 0.5. ECE = (4 * 0.7 + 6 * 0.5) / 10 = 0.58.
    confidences = np.r_[np.full(4, 0.95), np.zeros(6)]
    truth = np.r_[1, 0, 0, 0, 1, 1, 1, 0, 0, 0]
    table = reliability(truth, confidences)
    assert table.ece == pytest.approx(0.58)
    assert table.counts.sum() == 10 and np.isnan(table.mean_confidence[5])
    assert table.to_json()["mean_confidence"][5] is None


def test_a_confidence_of_one_falls_in_the_last_bin():
    table = reliability([1, 1], [1.0, 1.0], bins=4)
    assert table.counts.tolist() == [0, 0, 0, 2] and table.ece == 0


@pytest.mark.parametrize(
    "truth, scores, message",
    [([1], [1.5], "in \\[0, 1\\]"), ([1], [np.nan], "finite"), ([1, 0], [0.5], "same")],
)
def test_bad_input(truth, scores, message):
    with pytest.raises(ValueError, match=message):
        reliability(truth, scores)
