"""Reading and typing tidy tables, and discretisation (affordpcl.bayes.table / .discretize)."""

import numpy as np
import pandas as pd
import pytest

from affordpcl.bayes import Discretizer, column_kinds, parse_discretize_spec, prepare, read_table


def test_read_csv_skips_a_log_header_and_types_columns(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text(
        "# written by hand\n# scenario=acquisition\n"
        "action,objectTop,distance,count,ok\npoke,none,0.41,3,True\nnoAction,cart,0.0,1,False\n"
    )
    frame = read_table(path)
    assert list(frame.columns) == ["action", "objectTop", "distance", "count", "ok"]
    with pytest.raises(ValueError, match=r"integer column\(s\) \['count'\]"):
        column_kinds(frame)
    kinds = column_kinds(frame, integer="discrete")
    assert kinds == {
        "action": "discrete",
        "objectTop": "discrete",
        "distance": "continuous",
        "count": "discrete",
        "ok": "discrete",
    }
    typed = prepare(frame, kinds, state_names={"objectTop": ["blockLoad"]})
    assert list(typed["objectTop"].cat.categories) == ["blockLoad", "cart", "none"]
    assert typed["distance"].dtype == np.float64 and typed["count"].tolist() == ["3", "1"]


def test_a_robot_harness_log_is_read_through_its_schema(tmp_path):
    from affordpcl.robot import write_log
    from affordpcl.robot.log import SCHEMA

    row = {
        name: ("none" if dtype == "str" else 1 if dtype == "int64" else 0.5)
        for name, (dtype, _, _) in SCHEMA.items()
    }
    path = tmp_path / "log.csv"
    write_log(pd.DataFrame([row, row]), path)
    frame = read_table(path)
    assert list(frame.columns) == list(SCHEMA) and frame["objectTop"].tolist() == ["none", "none"]


def test_bad_tables_are_clear_errors(tmp_path):
    with pytest.raises(OSError, match="no such file"):
        read_table(tmp_path / "missing.csv")
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(ValueError, match="empty"):
        read_table(tmp_path / "empty.csv")
    (tmp_path / "header.csv").write_text("a,b\n")
    with pytest.raises(ValueError, match="empty"):
        read_table(tmp_path / "header.csv")
    (tmp_path / "t.parquet").write_bytes(b"PAR1")
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        with pytest.raises(OSError, match="pyarrow"):
            read_table(tmp_path / "t.parquet")
    frame = pd.DataFrame({"x": [1.0, np.nan], "s": ["a", "b"]})
    with pytest.raises(ValueError, match="missing or infinite"):
        prepare(frame, {"x": "continuous"})
    with pytest.raises(ValueError, match="non-numbers"):
        prepare(frame, {"s": "continuous"})
    with pytest.raises(ValueError, match="unknown column"):
        column_kinds(frame, kinds={"y": "discrete"})


def test_discretizer_rules():
    rng = np.random.default_rng(0)
    frame = pd.DataFrame(
        {
            "force": rng.normal(size=3000),
            "disp": rng.uniform(0, 0.05, 3000),
            "grip": rng.uniform(0, 0.08, 3000),
        }
    )
    rules = parse_discretize_spec("force=tertiles, disp=moved:0.01, grip=thresholds:0.02/0.04")
    assert rules == {
        "force": ("quantiles", 3),
        "disp": ("moved", 0.01),
        "grip": ("thresholds", (0.02, 0.04)),
    }
    binned = Discretizer(rules).fit_transform(frame)
    counts = binned["force"].value_counts()
    assert set(counts.index) == {"low", "mid", "high"} and counts.min() >= 990
    assert (binned["disp"] == "moved").tolist() == (frame["disp"] >= 0.01).tolist()
    assert list(binned["grip"].cat.categories) == ["<0.02", "[0.02,0.04)", ">=0.04"]
    fitted = Discretizer({"force": ("quantiles", 4)}).fit(frame)
    assert fitted.bin_of("force", -10.0) == "q1" and fitted.bin_of("force", 10.0) == "q4"
    for bad in (
        "force",
        "force=quantiles:1",
        "force=thresholds:2/1",
        "force=moved:x",
        "force=cubes",
    ):
        with pytest.raises(ValueError):
            parse_discretize_spec(bad)
    with pytest.raises(ValueError, match="not distinct"):
        Discretizer({"x": "tertiles"}).fit(pd.DataFrame({"x": [0.0] * 10 + [1.0]}))


def test_a_numeric_column_with_a_few_words_is_refused_by_name(tmp_path):
    """Read as text it would be a discrete variable of ~240 states; declared, it is one."""
    values = [f"{v:.3f}" for v in np.random.default_rng(0).uniform(0, 1, 240)]
    values[17], values[90] = "oops", "error"  # (pandas reads "n/a" as missing already)
    path = tmp_path / "typos.csv"
    path.write_text("action,distance\n" + "".join(f"poke,{v}\n" for v in values))
    frame = read_table(path)
    with pytest.raises(ValueError, match=r"column 'distance' holds numbers except 2 value\(s\)"):
        column_kinds(frame)
    assert column_kinds(frame, kinds={"distance": "discrete"})["distance"] == "discrete"
    # A few numeric codes among words is a discrete variable as it stands.
    codes = pd.DataFrame({"top": ["1", "2", "none", "3"] * 10})
    assert column_kinds(codes) == {"top": "discrete"}
