"""`affordpcl learn-bn TABLE`: learn a Bayesian network from a tidy table.

Column kinds: string/categorical/boolean columns are discrete, float columns
continuous, integer columns must be declared with --integer. Unless --columns
names the variables, bookkeeping columns of interaction logs
(:data:`BOOKKEEPING`), the simulator's ground truth (``true_*``) and columns
with missing values (parameters an action does not take) are left out. When a
``phase`` column exists only its ``train`` rows are learned from. For an
interaction log (it has an ``action`` column and effect columns) the default
tiers put object features and actions before effects and forbid object <->
action edges; ``--tiers none`` turns that off. A composite-object log
(``action``, ``objectBottom``, ``objectTop``, ``distance``) also gets P2's
table of predicted against observed poke distances; a log of the harness's
acquisition, maintenance or loss scenario learns just those four variables of
P2 Figs. 4-5 unless --columns says otherwise.
"""

from __future__ import annotations

import sys

from ._common import add_common, write_json

BOOKKEEPING = (
    "seed",
    "phase",
    "interaction",
    "episode",
    "step",
    "time",
    "timestamp",
    "index",
    "scenario",
    "version",
)


def add_parser(verbs) -> None:
    from ..bayes.choices import METHODS, SCORE_NAMES

    p = verbs.add_parser(
        "learn-bn",
        help="learn a Bayesian network from a tidy table (CSV)",
        description="Learn the structure and parameters of a discrete, Gaussian or "
        "conditional linear Gaussian network from a tidy table, print its "
        "edges and score, and optionally answer a query.",
    )
    p.add_argument(
        "table", help="tidy table: CSV (an interaction log is one) or Parquet (needs pyarrow)"
    )
    p.add_argument(
        "--score",
        required=True,
        choices=sorted(SCORE_NAMES),
        help="bic/aic: discrete; bge/bic-g: Gaussian; bic-cg/aic-cg: mixed (CLG)",
    )
    p.add_argument("--method", choices=METHODS, default="hc", help="hill climbing (default) or GES")
    p.add_argument(
        "--restarts",
        type=int,
        default=10,
        metavar="N",
        help="random restarts of hill climbing, seeded by --seed (default 10)",
    )
    p.add_argument(
        "--tiers",
        metavar="SPEC",
        help="'a,b,c > d,e': a variable's parents come from its own or earlier tiers; "
        "'none' for no tiers (default: object, action > effects for interaction logs)",
    )
    p.add_argument(
        "--discretize",
        metavar="SPEC",
        help="COL=RULE,...; RULE tertiles | quantiles:K | thresholds:T1/T2 | moved:T",
    )
    p.add_argument(
        "--integer",
        choices=("discrete", "continuous"),
        help="kind of integer columns (required when the table has any)",
    )
    p.add_argument("--columns", metavar="COLS", help="comma-separated columns to use (default all)")
    p.add_argument("--query", metavar="EVIDENCE", help="evidence 'var=value,...' for --target")
    p.add_argument("--target", metavar="VAR", help="variable whose distribution --query predicts")
    p.add_argument("--plot", metavar="PNG", help="draw the network to this PNG file")
    add_common(p)
    p.set_defaults(run=run)


def _parse_evidence(spec: str) -> dict:
    from ..bayes.table import parse_assignments

    return parse_assignments(spec, "var=value (query)")


def _typed_evidence(evidence, network, discretizer):
    from ..bayes.table import CONTINUOUS

    out = {}
    for name, value in evidence.items():
        if name not in network.kinds:
            raise ValueError(f"unknown query variable {name!r}; the network has {network.nodes}")
        if (
            discretizer is not None
            and name in getattr(discretizer, "edges_", {})
            and value not in discretizer.labels_[name]
        ):
            value = discretizer.bin_of(name, float(value))
        if network.kinds[name] == CONTINUOUS:
            try:
                value = float(value)
            except ValueError:
                raise ValueError(f"{name} is continuous: {value!r} is not a number") from None
        out[name] = value
    return out


def _warn_if_unseen(evidence, frame, table) -> None:
    """A warning on stderr when no row of the table has the discrete evidence: the answer
    then comes from the fallbacks for unseen cases, not from any observation of this one."""
    import numpy as np

    from ..bayes.table import states_of

    discrete = {name: value for name, value in evidence.items() if name in states_of(frame)}
    if not discrete:
        return
    seen = np.ones(len(frame), bool)
    for name, value in discrete.items():
        seen &= (frame[name].astype(str) == str(value)).to_numpy()
    if not seen.any():
        text = ", ".join(f"{name}={value}" for name, value in discrete.items())
        print(
            f"warning: no row of {table} has {text}; the answer rests on the fallbacks for "
            "unseen cases (for continuous variables the fit pooled over all rows, for discrete "
            "ones the BDeu prior's uniform columns), not on observations of this case",
            file=sys.stderr,
        )


def _select_columns(frame, args) -> list:
    from ..bayes import composite

    if args.columns:
        wanted = [c.strip() for c in args.columns.split(",") if c.strip()]
        unknown = [c for c in wanted if c not in frame.columns]
        if unknown:
            raise ValueError(f"unknown column(s) {unknown}; the table has {list(frame.columns)}")
        return wanted
    if composite.is_composite_experiment(frame):
        # Every other column (force, hue, ...) would be a parent candidate of distance; at
        # P2's 50 interactions per object their regressions overfit and the composite query
        # marginalises over them, so a composite log learns P2's variables unless told.
        print(
            f"composite-object log: learning P2's variables {', '.join(composite.VARIABLES)} "
            "(--columns to choose others)"
        )
        return list(composite.VARIABLES)
    kept = [c for c in frame.columns if c not in BOOKKEEPING and not c.startswith("true_")]
    incomplete = [c for c in kept if frame[c].isna().any()]
    if incomplete:
        print(f"left out (missing values): {', '.join(incomplete)}")
    return [c for c in kept if c not in incomplete]


#: seconds of structure search after which its progress is shown (on stderr)
PROGRESS_AFTER = 2.0


def _progress_after(seconds: float):
    """A progress callback that prints to stderr once the search has run `seconds`: short
    searches stay quiet, long ones (hundreds of columns) say what they are doing."""
    import time

    started = time.monotonic()

    def report(line: str) -> None:
        if time.monotonic() - started >= seconds:
            print(f"learn-bn: {line}", file=sys.stderr, flush=True)

    return report


def run(args) -> int:
    from ..bayes import composite
    from ..bayes.clg import HybridNetwork
    from ..bayes.discretize import Discretizer, parse_discretize_spec
    from ..bayes.structure import default_tiers, learn_structure, parse_tiers
    from ..bayes.table import column_kinds, prepare, read_table

    if bool(args.query) != bool(args.target):
        raise ValueError("--query and --target go together")
    raw = read_table(args.table)
    log = raw
    if "phase" in raw.columns:
        raw = composite.training_rows(raw)
    columns = _select_columns(raw, args)
    discretizer = None
    if args.discretize:
        discretizer = Discretizer(parse_discretize_spec(args.discretize))
        raw = discretizer.fit_transform(raw[columns])
    frame = prepare(
        raw,
        column_kinds(raw[columns], integer=args.integer),
        state_names=composite.declared_states(log, columns),
    )
    if args.tiers and args.tiers.strip().lower() != "none":
        tiers, forbidden = parse_tiers(args.tiers), set()
    elif args.tiers is None:
        tiers, forbidden = default_tiers(columns)
    else:
        tiers, forbidden = [], set()
    structure = learn_structure(
        frame,
        score=args.score,
        method=args.method,
        tiers=tiers,
        forbidden=forbidden,
        restarts=args.restarts,
        seed=args.seed,
        progress=_progress_after(PROGRESS_AFTER),
    )
    network = HybridNetwork.from_structure(structure).fit(frame)

    print(
        f"{args.table}: {len(frame)} rows, {len(columns)} variables, score {args.score} "
        f"({args.method}) = {structure.score:.2f}"
    )
    if tiers:
        print("tiers: " + " > ".join(", ".join(t) for t in tiers))
    print(f"{len(structure.edges)} edges:")
    for parent, child in structure.edges:
        print(f"  {parent} -> {child}")
    payload = {
        "edges": [list(e) for e in structure.edges],
        "score": args.score,
        "score_value": structure.score,
        "n_rows": len(frame),
        "method": args.method,
        "nodes": structure.nodes,
        "kinds": structure.kinds,
        "tiers": tiers,
    }
    if args.target:
        evidence = _typed_evidence(_parse_evidence(args.query), network, discretizer)
        result = network.query(args.target, evidence)  # first: it refuses unknown states
        _warn_if_unseen(evidence, frame, args.table)
        print(f"P({args.target} | {args.query}):")
        if hasattr(result, "probabilities"):
            for state, p in result.probabilities.items():
                print(f"  {state}: {p:.4f}")
        else:
            print(
                f"  mean {result.mean():.4g}, sd {result.sd():.4g} "
                f"({int((result.weights > 0).sum())} mixture component(s))"
            )
        payload["query"] = {"evidence": _parse_evidence(args.query), **result.to_dict()}
    if composite.is_composite_log(columns) and discretizer is None:
        rows = composite.composite_rows(network, log)
        print("poke distance, predicted against observed:")
        print(composite.format_rows(rows))
        payload["composite"] = [r.to_dict() for r in rows]
    if args.plot:
        from ..bayes.plot import plot_network

        plot_network(structure, args.plot)
        print(f"network drawn to {args.plot}")
    if args.json:
        write_json(args.json, payload)
    return 0
