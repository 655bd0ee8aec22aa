"""Tidy tables for network learning: reading them and typing their columns.

Design decisions
----------------
* A table is one row per interaction (or per sample), one column per
  variable. CSV is always readable; Parquet needs pyarrow, which affordpcl
  does not depend on, so a Parquet file without it is a clear ``OSError``.
* Column kinds follow the data types, not guesses about values: string,
  boolean and categorical columns are *discrete*, float columns
  *continuous*. Integer columns are ambiguous (a 0/1/2 code or a count); they
  must be declared with ``integer="discrete"`` or ``"continuous"`` (or per
  column with ``kinds=``), otherwise a ``ValueError`` names them. pgmpy would
  silently treat them as continuous (docs/algorithms.md section 13.9 item 4).
  A text column of numbers with a few words among them ("n/a") is refused,
  naming the column, unless its kind is declared: read as text it would be a
  discrete variable of hundreds of states.
* Discrete columns are cast to unordered ``category`` with sorted string
  states, continuous ones to float64, because pgmpy reads variable types
  from the pandas dtypes.
* Interaction logs written by the robot harness start with
  ``# affordpcl-log vN`` and a schema line; they are read and checked by
  :func:`affordpcl.robot.read_log`. Other leading ``#`` comment lines are
  skipped, so any commented CSV reads like a plain one.
"""

from __future__ import annotations

import os
import re

import numpy as np
import pandas as pd

DISCRETE = "discrete"
CONTINUOUS = "continuous"
KINDS = (DISCRETE, CONTINUOUS)
LOG_MAGIC = re.compile(r"# affordpcl-log v\d+\s*$")  # first line of affordpcl.robot.log's files


def _comment_lines(path) -> int:
    count = 0
    with open(path, encoding="utf-8") as stream:
        for line in stream:
            if not line.startswith("#"):
                break
            count += 1
    return count


def _is_interaction_log(path) -> bool:
    if path.endswith(".gz"):
        return False
    with open(path, encoding="utf-8", errors="replace") as stream:
        return LOG_MAGIC.match(stream.readline()) is not None


def read_table(path) -> pd.DataFrame:
    """Read a tidy table from CSV (``.csv``, ``.csv.gz``, ``.tsv``) or Parquet.

    Parameters
    ----------
    path : str or os.PathLike
        The file. Leading lines starting with ``#`` (an interaction log's
        header) are skipped.

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    OSError
        Missing or unreadable file, or Parquet without pyarrow.
    ValueError
        An empty table (no rows or no columns).
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise OSError(f"{path}: no such file")
    if path.endswith((".parquet", ".pq")):
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise OSError(
                f"{path}: reading Parquet needs pyarrow, which is not installed; "
                "write the table as CSV instead"
            ) from None
        frame = pd.read_parquet(path)
    elif _is_interaction_log(path):
        from ..robot.log import read_log

        frame = read_log(path)
    else:
        sep = "\t" if path.endswith((".tsv", ".tsv.gz")) else ","
        try:
            skip = 0 if path.endswith(".gz") else _comment_lines(path)
            frame = pd.read_csv(path, sep=sep, skiprows=skip)
        except pd.errors.EmptyDataError:
            raise ValueError(f"{path}: empty table") from None
        except (UnicodeDecodeError, pd.errors.ParserError) as error:
            raise OSError(f"{path}: not a readable CSV table ({error})") from None
    if frame.shape[0] == 0 or frame.shape[1] == 0:
        raise ValueError(f"{path}: empty table ({frame.shape[0]} rows, {frame.shape[1]} columns)")
    return frame


def column_kinds(
    frame: pd.DataFrame, integer: str | None = None, kinds: dict | None = None
) -> dict:
    """The kind (``"discrete"`` or ``"continuous"``) of every column.

    Parameters
    ----------
    frame : pandas.DataFrame
    integer : {"discrete", "continuous"} or None
        Kind of integer columns not named in `kinds`. None (default): an
        integer column not in `kinds` is an error.
    kinds : dict, optional
        Explicit kinds for some columns; they override the dtype rule.

    Returns
    -------
    dict
        Column name -> kind, in column order.
    """
    kinds = dict(kinds or {})
    for name, kind in list(kinds.items()) + ([("integer", integer)] if integer else []):
        if kind not in KINDS:
            raise ValueError(f"kind of {name!r} must be one of {KINDS}, not {kind!r}")
    unknown = sorted(set(kinds) - set(frame.columns))
    if unknown:
        raise ValueError(f"unknown column(s) {unknown}; the table has {list(frame.columns)}")
    result, ambiguous = {}, []
    for name in frame.columns:
        dtype = frame[name].dtype
        if name in kinds:
            result[name] = kinds[name]
        elif pd.api.types.is_bool_dtype(dtype) or not pd.api.types.is_numeric_dtype(dtype):
            _refuse_words_among_numbers(frame[name], name)
            result[name] = DISCRETE
        elif pd.api.types.is_float_dtype(dtype):
            result[name] = CONTINUOUS
        elif integer is not None:
            result[name] = integer
        else:
            ambiguous.append(name)
    if ambiguous:
        raise ValueError(
            f"integer column(s) {ambiguous} could be discrete codes or continuous "
            "quantities: declare them (integer='discrete'/'continuous' or kinds=;"
            " --integer on the command line)"
        )
    return result


# A text column whose values are nearly all numbers of many different values is a numeric
# column with a few typos ("n/a", "error"), not a variable of hundreds of states.
MOSTLY_NUMBERS = 0.9
MANY_VALUES = 20


def _refuse_words_among_numbers(column: pd.Series, name) -> None:
    values = column.dropna()
    numbers = pd.to_numeric(values, errors="coerce")
    if numbers.notna().mean() < MOSTLY_NUMBERS or numbers.nunique() <= MANY_VALUES:
        return
    words = values[numbers.isna()]
    raise ValueError(
        f"column {name!r} holds numbers except {len(words)} value(s) such as "
        f"{words.iloc[0]!r} (row {words.index[0]}): as text it would be a discrete variable of "
        f"{values.nunique()} states. Fix or remove those values, leave the column out "
        "(--columns), or, if its states are meant to be text, declare it with kinds="
    )


def prepare(frame: pd.DataFrame, kinds: dict, state_names: dict | None = None) -> pd.DataFrame:
    """A copy of `frame` restricted to `kinds`' columns, typed for pgmpy.

    Discrete columns become unordered categories whose states are the sorted
    string values, extended by `state_names` (states declared but never
    observed, such as ``objectTop = blockLoad``). Continuous columns become
    float64; missing or infinite values there are a ``ValueError``.
    """
    if frame.shape[0] == 0:
        raise ValueError("empty table: no rows")
    out = {}
    for name, kind in kinds.items():
        if name not in frame.columns:
            raise ValueError(f"unknown column {name!r}; the table has {list(frame.columns)}")
        column = frame[name]
        if kind == CONTINUOUS:
            try:
                values = column.to_numpy(dtype=np.float64)
            except (TypeError, ValueError):
                raise ValueError(
                    f"column {name!r} is declared continuous but holds "
                    f"non-numbers such as {column.iloc[0]!r}"
                ) from None
            if not np.isfinite(values).all():
                raise ValueError(f"column {name!r} has missing or infinite values")
            out[name] = values
        else:
            if column.isna().any():
                raise ValueError(f"column {name!r} has missing values")
            strings = column.astype(str)
            states = sorted(set(strings) | {str(s) for s in (state_names or {}).get(name, ())})
            out[name] = pd.Categorical(strings, categories=states)
    return pd.DataFrame(out, index=frame.index)


def states_of(frame: pd.DataFrame) -> dict:
    """Discrete column -> list of its declared states (categories)."""
    return {
        name: list(frame[name].cat.categories)
        for name in frame.columns
        if isinstance(frame[name].dtype, pd.CategoricalDtype)
    }


def parse_assignments(spec: str, form: str = "NAME=VALUE") -> dict:
    """``"a=1, b=x"`` -> ``{"a": "1", "b": "x"}`` (values stay strings); `form` names the error."""
    out = {}
    for item in filter(None, (part.strip() for part in spec.split(","))):
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"{item!r} is not {form}")
        out[name.strip()] = value.strip()
    return out
