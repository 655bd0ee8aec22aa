"""`learn-bn` on a wide continuous table (issue 12: 200 columns with --score bic-cg --tiers none
did not finish in 300 s): it finishes, finds the known edges and reports its progress.

The table: 100 independent pairs of columns, b_k = a_k + N(0, 0.5^2), so the true skeleton is
the 100 pair edges (orientation within a pair is not identifiable). With 19,900 candidate pairs
BIC also admits chance correlations: an edge gains when N r^2 / 2 > (log N) / 2, |z| > 2.6 at
N = 1000, about 1% of the independent pairs, before the greedy search's own selection.
"""

import json

import numpy as np
import pandas as pd

from affordpcl.cli import learn_bn, main


def test_a_200_column_continuous_table_is_learned_with_progress(tmp_path, capsys, monkeypatch):
    rng = np.random.default_rng(0)
    a = rng.normal(size=(1000, 100))
    b = a + 0.5 * rng.normal(size=a.shape)
    columns = {}
    for k in range(100):
        columns[f"a{k:03d}"], columns[f"b{k:03d}"] = a[:, k], b[:, k]
    table, out = tmp_path / "wide.csv", tmp_path / "wide.json"
    pd.DataFrame(columns).to_csv(table, index=False)
    monkeypatch.setattr(learn_bn, "PROGRESS_AFTER", 0.0)  # every line, however fast
    args = ["learn-bn", str(table), "--score", "bic-cg", "--tiers", "none", "--restarts", "0"]
    assert main([*args, "--json", str(out)]) == 0
    skeleton = {frozenset(e) for e in json.loads(out.read_text())["edges"]}
    pairs = {frozenset((f"a{k:03d}", f"b{k:03d}")) for k in range(100)}
    assert pairs <= skeleton and len(skeleton - pairs) <= 0.01 * 19900
    assert "learn-bn: climb 1/1 done: " in capsys.readouterr().err
