"""What an evaluation produced: the confidences of every run, and the numbers of paper 1's tables.

An :class:`EvaluationResult` keeps the raw material (the ground truth of the
test views and the confidences each run predicted for them) and derives every
table entry from it, so that the tables, the JSON and the plots can never
disagree. Runs are averaged last: object-wise S and mean confidences are means
over all (run, view) pairs of the object (Tables 2 and 3), affordance-wise S
is computed per run over all test views and then averaged (Table 4), ROC
curves are threshold-averaged over runs (Fig. 3, docs/algorithms.md section 11).

Per-affordance ROC curves and AUCs rank the learner's presence scores
(`predict_scores`: defined for every affordance, predicted or not), since the
question they answer is how well one affordance's score sorts the views that
have it from those that do not; their AUC is exact (`rank_auc`). The same
on paper 1's confidences, zero wherever an affordance is not inferred, is
kept beside it (`affordance_confidence_auc`). A per-affordance AUC is defined
only where the test set holds both views with and without the affordance;
those without are listed in `undefined_auc` and written as null in the JSON
rather than silently dropped or set to 0.5.

Test objects that the scene pipeline never found (`unseen`: no test view at
all) are part of the result: each is an object nothing was predicted for, S =
0, so Table 3, the mean, the categories and the JSON count them alike. The
view-wise numbers (Table 4, ROC) are over the views that exist.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..corpus import AFFORDANCES
from .calibration import Reliability, reliability
from .roc import AveragedRoc, average_roc, rank_auc, roc_curve
from .similarity import affordance_similarity, similarity

RESULT_VERSION = 4


@dataclass(eq=False)
class EvaluationResult:
    """Confidences of `runs` trained models on one test set, and what follows from them.

    Attributes
    ----------
    name : str
        The training scenario (a column of Tables 3 and 4).
    protocol : str
        "train_test" or "leave_one_object_out".
    Y : (n, T) uint8 ground truth of the test views.
    groups, categories : (n,) str, the object id and category of each test view.
    confidences : (runs, n, T) float in [0, 1], 0 = affordance not predicted.
    scores : (runs, n, T) presence scores in [0, 1] (`predict_scores`), or None to
        rank the confidences themselves.
    profiles : dict mapping a label vector (tuple of 0/1) to a name (the categories
        that carry it): the families a prediction can be confused with.
    thresholds : the ROC thresholds (ascending).
    negative_rate : "fdr" or "fallout" (see `similarity`).
    info : JSON-ready provenance (seed, per-affordance draw size, training sizes, ...).
    unseen : {object id: {"category": str, "labels": (T,) 0/1}} of the test objects
        without any view (the scene pipeline never found them): S = 0, nothing predicted.
    """

    name: str
    protocol: str
    Y: np.ndarray
    groups: np.ndarray
    categories: np.ndarray
    confidences: np.ndarray
    profiles: dict
    thresholds: np.ndarray
    negative_rate: str = "fdr"
    info: dict = field(default_factory=dict)
    affordances: tuple = AFFORDANCES
    scores: np.ndarray | None = None
    unseen: dict = field(default_factory=dict)

    def __post_init__(self):
        if np.ndim(self.confidences) != 3:
            raise ValueError(
                f"confidences must be (runs, n, T), got shape {np.shape(self.confidences)}"
            )
        runs, n, t = np.shape(self.confidences)
        if np.shape(self.Y) != (n, t) or len(self.groups) != n or len(self.categories) != n:
            raise ValueError(
                f"confidences {np.shape(self.confidences)} do not match Y "
                f"{np.shape(self.Y)}, {len(self.groups)} groups and "
                f"{len(self.categories)} categories"
            )
        if len(self.affordances) != t:
            raise ValueError(f"{t} label columns but {len(self.affordances)} affordance names")
        if runs < 1 or n < 1:
            raise ValueError("an evaluation needs at least one run and one test view")
        if self.scores is not None and np.shape(self.scores) != np.shape(self.confidences):
            raise ValueError(
                f"scores {np.shape(self.scores)} do not match the confidences "
                f"{np.shape(self.confidences)}"
            )
        seen = set(map(str, self.groups))
        for object_id, entry in self.unseen.items():
            if object_id in seen:
                raise ValueError(f"unseen object {object_id!r} has test views")
            if np.shape(entry.get("labels")) != (t,) or not isinstance(entry.get("category"), str):
                raise ValueError(f"unseen object {object_id!r} needs a category and {t} labels")

    def subset(self, object_ids, name: str | None = None) -> EvaluationResult:
        """The same runs restricted to the views of `object_ids` (those not tested are
        ignored), e.g. the test objects whose meshes are at metric scale."""
        wanted = {str(g) for g in object_ids}
        keep = np.isin(self.groups, list(wanted))
        if not keep.any():
            raise ValueError("none of the given objects has test views in this evaluation")
        return EvaluationResult(
            name or self.name,
            self.protocol,
            self.Y[keep],
            self.groups[keep],
            self.categories[keep],
            self.confidences[:, keep],
            self.profiles,
            self.thresholds,
            self.negative_rate,
            {**self.info, "subset_of": self.name},
            self.affordances,
            None if self.scores is None else self.scores[:, keep],
            {g: entry for g, entry in self.unseen.items() if g in wanted},
        )

    # ------------------------------------------------------------------ objects

    @property
    def runs(self) -> int:
        return len(self.confidences)

    @cached_property
    def found_object_ids(self) -> list:
        """Test objects with views, in the order they first appear."""
        _, first = np.unique(self.groups, return_index=True)
        return [str(self.groups[k]) for k in np.sort(first)]

    @property
    def object_ids(self) -> list:
        """Every test object: those with views, then the unseen ones."""
        return self.found_object_ids + list(self.unseen)

    @cached_property
    def _view_similarity(self) -> np.ndarray:
        """(runs, n) S of every view in every run."""
        return np.array(
            [similarity(self.Y, c, negative_rate=self.negative_rate) for c in self.confidences]
        )

    @cached_property
    def object_similarity(self) -> dict:
        """{object id: mean S over its views and the runs; 0 for an unseen object} (Table 3,
        one column)."""
        found = {
            g: float(self._view_similarity[:, self.groups == g].mean())
            for g in self.found_object_ids
        }
        return {**found, **dict.fromkeys(self.unseen, 0.0)}

    @cached_property
    def object_confidence(self) -> dict:
        """{object id: (T,) mean confidence over its views and the runs; zeros for an unseen
        object} (Table 2's cells)."""
        found = {
            g: self.confidences[:, self.groups == g].mean(axis=(0, 1))
            for g in self.found_object_ids
        }
        return {**found, **{g: np.zeros(len(self.affordances)) for g in self.unseen}}

    def object_truth(self, object_id) -> np.ndarray:
        """(T,) ground truth of one object (Table 2's grey shading)."""
        if object_id in self.unseen:
            return np.asarray(self.unseen[object_id]["labels"], dtype=np.uint8)
        return self.Y[np.flatnonzero(self.groups == object_id)[0]]

    def object_category(self, object_id) -> str:
        if object_id in self.unseen:
            return self.unseen[object_id]["category"]
        return str(self.categories[np.flatnonzero(self.groups == object_id)[0]])

    @property
    def mean_similarity(self) -> float:
        """Mean over every test object of the object-wise S (Table 3's bottom row)."""
        return float(np.mean(list(self.object_similarity.values())))

    @property
    def mean_found_similarity(self) -> float:
        """The same mean over the test objects the pipeline found."""
        return float(np.mean([self.object_similarity[g] for g in self.found_object_ids]))

    @cached_property
    def category_similarity(self) -> dict:
        """{category: mean object-wise S of its objects}: corpora are dominated by a few
        categories (boxes and cans), so this says which families limit the mean."""
        by_category: dict = {}
        for g, s in self.object_similarity.items():
            by_category.setdefault(self.object_category(g), []).append(s)
        return {c: float(np.mean(v)) for c, v in sorted(by_category.items())}

    # ------------------------------------------------------------------ affordances

    @cached_property
    def affordance_similarity(self) -> np.ndarray:
        """(T,) affordance-wise S over all test views, mean over runs (Table 4, one row)."""
        return np.mean(
            [
                affordance_similarity(self.Y, c, negative_rate=self.negative_rate)
                for c in self.confidences
            ],
            axis=0,
        )

    @cached_property
    def roc(self) -> AveragedRoc:
        """ROC of all pooled (view, affordance) pairs, threshold-averaged over runs."""
        return average_roc([roc_curve(self.Y, c, self.thresholds) for c in self.confidences])

    def _defined_columns(self):
        """(t, name, column of Y) of the affordances whose AUC is defined."""
        for t, name in enumerate(self.affordances):
            column = self.Y[:, t]
            if 0 < column.sum() < len(column):
                yield t, name, column

    @cached_property
    def affordance_roc(self) -> dict:
        """{affordance: AveragedRoc, with exact AUCs} of the presence scores, for the
        affordances whose AUC is defined."""
        runs = self.confidences if self.scores is None else self.scores
        return {
            name: average_roc(
                [roc_curve(column, r[:, t], self.thresholds) for r in runs],
                [rank_auc(column, r[:, t]) for r in runs],
            )
            for t, name, column in self._defined_columns()
        }

    @cached_property
    def affordance_confidence_auc(self) -> dict:
        """{affordance: mean exact AUC over runs} of paper 1's confidences (0 where not
        inferred), for comparison with `affordance_roc`."""
        return {
            name: float(np.mean([rank_auc(column, c[:, t]) for c in self.confidences]))
            for t, name, column in self._defined_columns()
        }

    @property
    def undefined_auc(self) -> list:
        """Affordances without both classes in the test set: no ROC, no AUC."""
        return [a for a in self.affordances if a not in self.affordance_roc]

    @cached_property
    def calibration(self) -> Reliability:
        """Reliability table and ECE of the confidences over every (run, view, affordance)
        pair (docs/algorithms.md section 11)."""
        return reliability(np.broadcast_to(self.Y, self.confidences.shape), self.confidences)

    @property
    def affordance_auc_mean(self) -> float:
        """Mean presence-score AUC over the affordances where it is defined (nan when none is)."""
        aucs = [r.auc_mean for r in self.affordance_roc.values()]
        return float(np.mean(aucs)) if aucs else float("nan")

    @property
    def affordance_confidence_auc_mean(self) -> float:
        """The same mean over `affordance_confidence_auc` (paper 1's confidences)."""
        aucs = list(self.affordance_confidence_auc.values())
        return float(np.mean(aucs)) if aucs else float("nan")

    # ------------------------------------------------------------------ confusion

    def profile_of(self, scores: np.ndarray) -> str:
        """Name of the family whose label vector equals the predicted set s > 0."""
        predicted = tuple(int(v) for v in (np.asarray(scores) > 0))
        if not any(predicted):
            return "(nothing)"
        return self.profiles.get(predicted, "(other set)")

    @cached_property
    def family_confusion(self) -> tuple[list, list, np.ndarray]:
        """(test categories, predicted families, fractions): row c, column f is the fraction
        of category c's (run, view) predictions whose predicted set is family f's label vector."""
        rows = sorted(set(map(str, self.categories)))
        names = [[self.profile_of(s) for s in run] for run in self.confidences]
        columns = sorted({n for run in names for n in run})
        counts = np.zeros((len(rows), len(columns)))
        row_of = {c: k for k, c in enumerate(rows)}
        column_of = {c: k for k, c in enumerate(columns)}
        for run in names:
            for category, name in zip(self.categories, run):
                counts[row_of[str(category)], column_of[name]] += 1
        return rows, columns, counts / counts.sum(axis=1, keepdims=True)

    # ------------------------------------------------------------------ output

    def to_json(self) -> dict:
        """JSON-ready dict: the issue's schema plus provenance, ROC curve and confusion."""
        s_aff = self.affordance_similarity
        aff_roc = self.affordance_roc
        confidence_auc = self.affordance_confidence_auc
        rows, columns, fractions = self.family_confusion
        return {
            "result_version": RESULT_VERSION,
            "name": self.name,
            "protocol": self.protocol,
            "runs": self.runs,
            "negative_rate": self.negative_rate,
            "objects": {
                g: {
                    "similarity": self.object_similarity[g],
                    "category": self.object_category(g),
                    "truth": [a for a, v in zip(self.affordances, self.object_truth(g)) if v],
                    "n_views": int(np.sum(self.groups == g)),
                    "found": g not in self.unseen,
                    "confidence": dict(
                        zip(self.affordances, map(float, self.object_confidence[g]))
                    ),
                }
                for g in self.object_ids
            },
            "affordances": {
                a: {
                    "similarity": float(s_aff[t]),
                    "auc": aff_roc[a].auc_mean if a in aff_roc else None,
                    "auc_sd": aff_roc[a].auc_sd if a in aff_roc else None,
                    "auc_confidence": confidence_auc.get(a),
                }
                for t, a in enumerate(self.affordances)
            },
            "mean_similarity": self.mean_similarity,
            "mean_similarity_found": self.mean_found_similarity,
            "unseen_objects": list(self.unseen),
            "mean_affordance_similarity": float(np.mean(s_aff)),
            "categories": self.category_similarity,
            "mean_category_similarity": float(np.mean(list(self.category_similarity.values()))),
            "auc": {
                "mean": self.roc.auc_mean,
                "sd": self.roc.auc_sd,
                "per_affordance_mean": self.affordance_auc_mean,
                "per_affordance_confidence_mean": self.affordance_confidence_auc_mean,
                "undefined_affordances": self.undefined_auc,
            },
            "calibration": self.calibration.to_json(),
            "roc": {
                "thresholds": self.roc.mean.thresholds.tolist(),
                "fpr": self.roc.mean.fpr.tolist(),
                "tpr": self.roc.mean.tpr.tolist(),
            },
            "family_confusion": {
                "categories": rows,
                "predicted": columns,
                "fractions": fractions.round(4).tolist(),
            },
            "info": self.info,
        }


def label_profiles(Y, categories) -> dict:
    """{label vector: "cat_a/cat_b"}: each distinct label vector named by its categories."""
    names: dict = {}
    for labels, category in zip(np.asarray(Y), categories):
        names.setdefault(tuple(int(v) for v in labels), set()).add(str(category) or "?")
    return {key: "/".join(sorted(value)) for key, value in names.items()}
