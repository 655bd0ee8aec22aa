"""Paper 1's training protocol pieces (ALGORITHMS.md 2.3)."""
from __future__ import annotations

import numpy as np


def balanced_draw(Y, *, per_affordance: int = 50, seed: int = 0) -> np.ndarray:
    """Indices of a balanced training draw: for every affordance, `per_affordance`
    samples drawn uniformly (without replacement) among those that have it; the
    union, deduplicated and sorted. Co-occurring labels make some affordances
    exceed the count; an affordance with fewer samples contributes all of them.
    """
    Y = np.asarray(Y)
    if Y.ndim != 2 or not np.isin(Y, (0, 1)).all():
        raise ValueError("Y must be a 2-D 0/1 label matrix")
    if isinstance(per_affordance, bool) or int(per_affordance) != per_affordance or per_affordance < 1:
        raise ValueError(f"per_affordance must be a positive integer, got {per_affordance!r}")
    rng = np.random.default_rng(seed)
    chosen = []
    for t in range(Y.shape[1]):
        having = np.flatnonzero(Y[:, t])
        take = min(int(per_affordance), len(having))
        chosen.append(rng.choice(having, size=take, replace=False))
    return np.unique(np.concatenate(chosen)) if chosen else np.empty(0, dtype=np.int64)
