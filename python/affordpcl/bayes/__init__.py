"""Affordances as Bayesian networks learned from interaction (paper 2, on pgmpy).

* :mod:`.table` reads tidy tables and types their columns (discrete /
  continuous); :mod:`.discretize` bins continuous columns by documented rules;
* :mod:`.scores` adds the BGe score pgmpy lacks and :mod:`.local_scores` the
  likelihood scores (BIC/AIC, discrete, Gaussian, CLG) from sufficient
  statistics; :mod:`.search` is the incremental hill climbing; :mod:`.structure`
  learns DAGs (hill climbing with tiers, GES as a cross-check);
* :mod:`.clg` fits conditional linear Gaussian parameters and answers exact
  queries; :mod:`.queries` phrases P2's affordance queries;
* :mod:`.composite` reproduces P2's composite-object experiments and
  :mod:`.decomposition` the experimental operators of P2 4.3;
* :mod:`.plot` draws a network.

Names load on first use (`affordpcl._lazy`): pgmpy only when a network is learned.
"""

from .._lazy import lazy_exports

_EXPORTS = {
    "DiscreteResult": "clg",
    "HybridNetwork": "clg",
    "MixtureResult": "clg",
    "EXPECTED_PARENTS": "composite",
    "CompositeReport": "composite",
    "composite_report": "composite",
    "learn_composite": "composite",
    "compose": "decomposition",
    "decompose": "decomposition",
    "divergence": "decomposition",
    "equivalent": "decomposition",
    "salient_features": "decomposition",
    "selective_composition": "decomposition",
    "Discretizer": "discretize",
    "parse_discretize_spec": "discretize",
    "action_selection": "queries",
    "affordance_presence": "queries",
    "effect_prediction": "queries",
    "object_recognition": "queries",
    "BGe": "scores",
    "SCORES": "structure",
    "Structure": "structure",
    "default_tiers": "structure",
    "learn_structure": "structure",
    "parse_tiers": "structure",
    "shd": "structure",
    "structure_score": "structure",
    "column_kinds": "table",
    "prepare": "table",
    "read_table": "table",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
