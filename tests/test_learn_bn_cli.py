"""`affordpcl learn-bn`: JSON schema, query output, plot, and exit code 2 on bad input.

Tables are samples of the known networks in tests/bayes_networks.py and the
robot-harness stand-in log (standin_log), written to CSV.
"""

import json

import numpy as np
import pytest

from affordpcl.cli import main
from bayes_networks import (
    DISCRETE_EDGES,
    discrete_network,
    discrete_sample,
    gaussian_coefficients,
    gaussian_sample,
    standin_log,
)


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    root = tmp_path_factory.mktemp("learn_bn")
    paths = {
        "discrete": root / "disc.csv",
        "gauss": root / "gauss.csv",
        "log": root / "maint.csv",
        "ints": root / "ints.csv",
        "empty": root / "empty.csv",
    }
    discrete_sample(3000, seed=1).to_csv(paths["discrete"], index=False)
    gaussian_sample(1500, seed=1).to_csv(paths["gauss"], index=False)
    log = standin_log("maintenance", 50, seed=0)
    paths["log"].write_text("# affordpcl-log scenario=maintenance\n" + log.to_csv(index=False))
    paths["ints"].write_text("a,b\n1,2\n2,3\n")
    paths["empty"].write_text("a,b\n")
    return paths


def test_discrete_table_json_and_query(tables, tmp_path, capsys):
    out = tmp_path / "out.json"
    tiers = "colour,size,shape,mass,action > contact,force,gripper,move"
    assert (
        main(
            [
                "learn-bn",
                str(tables["discrete"]),
                "--score",
                "bic",
                "--tiers",
                tiers,
                "--query",
                "action=s1,shape=s0",
                "--target",
                "move",
                "--json",
                str(out),
            ]
        )
        == 0
    )
    payload = json.loads(out.read_text())
    assert payload["score"] == "bic" and payload["n_rows"] == 3000
    edges = {tuple(e) for e in payload["edges"]}
    assert len(edges ^ set(DISCRETE_EDGES)) <= 1
    probabilities = payload["query"]["probabilities"]
    assert set(probabilities) == {"s0", "s1"} and sum(probabilities.values()) == pytest.approx(1.0)
    # The answer itself: variable elimination on the network that generated the rows gives
    # P(move = s0 | action = s1, shape = s0) = 0.922; 3000 rows (about 250 with this
    # evidence) gave 0.910, a standard error of about 0.017 away.
    from pgmpy.inference import VariableElimination

    exact = VariableElimination(discrete_network()).query(
        ["move"], evidence={"action": "s1", "shape": "s0"}, show_progress=False
    )
    for state, value in zip(exact.state_names["move"], exact.values):
        assert probabilities[state] == pytest.approx(value, abs=0.03), state
    printed = capsys.readouterr().out
    assert "contact -> move" in printed and "P(move | action=s1,shape=s0)" in printed


def test_composite_log_prints_the_prediction_table_and_plots(tables, tmp_path, capsys):
    out, png = tmp_path / "m.json", tmp_path / "m.png"
    assert (
        main(
            [
                "learn-bn",
                str(tables["log"]),
                "--score",
                "aic-cg",
                "--target",
                "distance",
                "--query",
                "action=poke,objectBottom=cart,objectTop=blockLoad",
                "--json",
                str(out),
                "--plot",
                str(png),
            ]
        )
        == 0
    )
    payload = json.loads(out.read_text())
    assert {tuple(e) for e in payload["edges"]} >= {
        ("action", "distance"),
        ("objectBottom", "distance"),
    }
    assert not [e for e in payload["edges"] if "objectTop" in e]
    assert payload["n_rows"] == 100  # the 'train' phase only
    assert payload["query"]["mean"] == pytest.approx(45.0, abs=3.0)
    rows = {(r["bottom"], r["top"]): r for r in payload["composite"]}
    assert not rows[("cart", "blockLoad")]["trained"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "predicted against observed" in capsys.readouterr().out


def _grip_query(table, evidence: str, out) -> dict:
    """The JSON query of `learn-bn TABLE --score bge --method ges` for grip given `evidence`."""
    args = ["learn-bn", str(table), "--score", "bge", "--method", "ges", "--query", evidence]
    assert main([*args, "--target", "grip", "--json", str(out)]) == 0
    return json.loads(out.read_text())["query"]


def test_gaussian_table_with_bge_and_discretised_table(tables, tmp_path):
    out = tmp_path / "g.json"
    query = _grip_query(tables["gauss"], "pos=1.0", out)
    assert query["type"] == "continuous" and query["sd"] > 0
    # grip = b_size size + b_pos pos + b_ecc ecc + N(0, 1) with standard normal roots, so
    # grip | pos = 1 ~ N(b_pos, 1 + b_size^2 + b_ecc^2): 0.529 and sd 1.618 (learned from
    # 1500 rows: 0.505 and 1.597).
    beta = gaussian_coefficients(0)
    assert query["mean"] == pytest.approx(beta[("pos", "grip")], abs=0.1)
    sd = np.sqrt(1 + beta[("size", "grip")] ** 2 + beta[("ecc", "grip")] ** 2)
    assert query["sd"] == pytest.approx(sd, abs=0.08)
    # With every parent given, the conditional is the generating regression itself.
    evidence = {"size": 1.0, "pos": 0.5, "ecc": -1.0}
    query = _grip_query(tables["gauss"], ",".join(f"{k}={v}" for k, v in evidence.items()), out)
    mean = sum(beta[(k, "grip")] * v for k, v in evidence.items())
    assert query["mean"] == pytest.approx(mean, abs=0.1)
    assert query["sd"] == pytest.approx(1.0, abs=0.05)
    assert (
        main(
            [
                "learn-bn",
                str(tables["gauss"]),
                "--score",
                "bic",
                "--columns",
                "pos,grip,slip",
                "--restarts",
                "2",
                "--discretize",
                "pos=tertiles,grip=tertiles,slip=quantiles:4",
                "--query",
                "pos=1.5",
                "--target",
                "grip",
                "--json",
                str(out),
            ]
        )
        == 0
    )
    assert set(json.loads(out.read_text())["query"]["probabilities"]) == {"low", "mid", "high"}


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--score", "bic", "--columns", "colour,nope"], "unknown column"),
        (["--score", "bic", "--tiers", "colour > nope"], "unknown column"),
        (["--score", "bge"], "needs continuous"),
        (["--score", "bic", "--query", "action=s1"], "go together"),
        (["--score", "bic", "--query", "action=zz", "--target", "move"], "not a state"),
    ],
)
def test_bad_input_exits_2_with_one_line(tables, capsys, argv, message):
    assert main(["learn-bn", str(tables["discrete"]), "--restarts", "0", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_bad_tables_and_scores_exit_2(tables, capsys):
    assert main(["learn-bn", str(tables["empty"]), "--score", "bic"]) == 2
    assert "empty table" in capsys.readouterr().err
    assert main(["learn-bn", str(tables["ints"]), "--score", "bic"]) == 2
    assert "--integer" in capsys.readouterr().err
    with pytest.raises(SystemExit) as stop:
        main(["learn-bn", str(tables["discrete"]), "--score", "bdeu"])
    assert stop.value.code == 2


def test_a_query_on_unseen_evidence_warns_what_the_answer_rests_on(tmp_path, capsys):
    rows = [("a", "x", 1.0 + 0.01 * k) for k in range(30)] + [
        ("b", "y", 2.0 + 0.01 * k) for k in range(30)
    ]
    path = tmp_path / "unseen.csv"
    path.write_text("obj,top,distance\n" + "".join(f"{o},{t},{d}\n" for o, t, d in rows))
    argv = ["learn-bn", str(path), "--score", "bic-cg", "--tiers", "obj,top > distance"]
    assert main([*argv, "--query", "obj=a,top=y", "--target", "distance"]) == 0
    error = capsys.readouterr().err
    assert "warning: no row of" in error and "obj=a, top=y" in error and "pooled" in error
    assert main([*argv, "--query", "obj=a,top=x", "--target", "distance"]) == 0
    assert "warning" not in capsys.readouterr().err
