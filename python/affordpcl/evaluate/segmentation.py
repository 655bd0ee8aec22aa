"""Scoring a segmentation against per-point ground-truth object ids.

Both label arrays are flat, one entry per input point, with a negative value
for "no object" (plane, background, missing depth) and object ids >= 0.
`score_segmentation` first maps a data set's raw labels to that form by its
label convention (`TRUTH_CONVENTIONS`), then scores parts found, splits,
merges, false objects and the ARI (algorithms.md, "Scoring a segmentation").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import choice, count, fraction
from ..choices import TRUTH_CONVENTIONS  # light: the CLI offers them


def _labels(array, name: str) -> np.ndarray:
    array = np.asarray(array).reshape(-1)
    if not np.issubdtype(array.dtype, np.integer):
        raise TypeError(f"{name} must hold integer labels, got dtype {array.dtype}")
    return array


def segmentation_ari(truth, predicted) -> float:
    """Adjusted Rand index over the points that either labelling puts in an object.

    Points in no object in both labellings are left out (they would inflate the
    score with the table). A point in no object in one labelling is a cluster
    of its own there, so objects bleeding into the table, objects missed and
    segments made of background all lower the index.
    """
    truth, predicted = _labels(truth, "truth"), _labels(predicted, "predicted")
    if truth.shape != predicted.shape:
        raise ValueError(f"label arrays differ in length: {truth.size} vs {predicted.size}")
    used = (truth >= 0) | (predicted >= 0)
    if not used.any():
        raise ValueError("neither labelling has any object point")
    from sklearn.metrics import adjusted_rand_score  # here: the module is imported by --help

    return float(adjusted_rand_score(_singletons(truth[used]), _singletons(predicted[used])))


def _singletons(labels: np.ndarray) -> np.ndarray:
    """Labels with every negative ("no object") entry turned into a cluster of its own."""
    out = labels.astype(np.int64)
    missing = out < 0
    out[missing] = out.max(initial=-1) + 1 + np.arange(missing.sum())
    return out


@dataclass(frozen=True)
class ObjectMatch:
    """The predicted segment that best overlaps one ground-truth object."""

    truth_id: int
    predicted_id: int  # -1 when no segment overlaps the object
    iou: float
    truth_size: int


def match_objects(truth, predicted) -> list[ObjectMatch]:
    """For each ground-truth object, the predicted segment with the highest IoU."""
    truth, predicted = _labels(truth, "truth"), _labels(predicted, "predicted")
    if truth.shape != predicted.shape:
        raise ValueError(f"label arrays differ in length: {truth.size} vs {predicted.size}")
    predicted_sizes = dict(zip(*np.unique(predicted[predicted >= 0], return_counts=True)))
    matches = []
    for truth_id in np.unique(truth[truth >= 0]):
        members = truth == truth_id
        overlap_ids, overlaps = np.unique(predicted[members & (predicted >= 0)], return_counts=True)
        best_id, best_iou = -1, 0.0
        for pid, inter in zip(overlap_ids, overlaps):
            iou = inter / (members.sum() + predicted_sizes[pid] - inter)
            if iou > best_iou:
                best_id, best_iou = int(pid), float(iou)
        matches.append(ObjectMatch(int(truth_id), best_id, best_iou, int(members.sum())))
    return matches


def truth_parts(raw, convention: str = "mosd") -> tuple[np.ndarray, np.ndarray]:
    """(parts, has_truth): part id per point (-1: table or background), and which
    points carry ground truth at all, from raw labels read by `convention`."""
    raw = _labels(raw, "truth")
    choice("convention", convention, TRUTH_CONVENTIONS)
    if raw.size and raw.min() < 0:
        raise ValueError(f"truth labels must be >= 0, got {raw.min()}")
    raw = raw.astype(np.int64)
    if convention == "mosd":
        return np.where(raw >= 10, raw, -1), raw != 0
    return np.where(raw != 0, raw, -1), np.ones(raw.shape, dtype=bool)


def check_scoring(convention: str, min_part_points: int, iou: float) -> tuple[int, float]:
    """The scoring parameters validated: (min_part_points, iou)."""
    choice("convention", convention, TRUTH_CONVENTIONS)
    if fraction("iou", iou) == 0:
        raise ValueError("iou must be in (0, 1], got 0")
    return count("min_part_points", min_part_points), float(iou)


@dataclass(frozen=True)
class SegmentationScore:
    """How one segmentation of a frame compares with its ground-truth parts.

    parts holds the best match of every part of at least min_part_points
    points; smaller parts are only counted (n_small_parts) and enter the ARI.
    Segment ids are those of the predicted labels, part ids the raw truth values.
    """

    parts: tuple[ObjectMatch, ...]
    iou_threshold: float
    n_segments: int
    n_small_parts: int
    over_segmented: tuple[int, ...]  # parts holding most of two or more segments
    under_segmented: tuple[int, ...]  # segments holding most of two or more parts
    false_objects: tuple[int, ...]  # segments lying mostly on the table or background
    ari: float | None  # None when neither labelling has an object point

    @property
    def found(self) -> tuple[int, ...]:
        return tuple(m.truth_id for m in self.parts if m.iou >= self.iou_threshold)

    @property
    def mean_best_iou(self) -> float | None:
        return float(np.mean([m.iou for m in self.parts])) if self.parts else None

    def to_dict(self) -> dict:
        return {
            "n_parts": len(self.parts),
            "n_found": len(self.found),
            "mean_best_iou": self.mean_best_iou,
            "n_over_segmented": len(self.over_segmented),
            "n_under_segmented": len(self.under_segmented),
            "n_false_objects": len(self.false_objects),
            "ari": self.ari,
            "n_segments": self.n_segments,
            "n_small_parts": self.n_small_parts,
            "parts": [
                {
                    "part": m.truth_id,
                    "points": m.truth_size,
                    "segment": None if m.predicted_id < 0 else m.predicted_id,
                    "iou": m.iou,
                }
                for m in self.parts
            ],
            "over_segmented": list(self.over_segmented),
            "under_segmented": list(self.under_segmented),
            "false_objects": list(self.false_objects),
        }


def score_segmentation(
    truth,
    predicted,
    *,
    convention: str = "mosd",
    min_part_points: int = 200,
    iou: float = 0.5,
    valid=None,
) -> SegmentationScore:
    """Score per-point segment labels against raw ground-truth labels.

    Parameters
    ----------
    truth : raw labels of the data set, read by `convention` ("mosd" or "plain",
        see TRUTH_CONVENTIONS); points without truth are left out of every count.
    predicted : segment ids >= 0, negative for no object (`Segmentation.labels`).
    min_part_points : parts with fewer points are not scored as parts.
    iou : a part is found when a segment has at least this IoU with it.
    valid : optional boolean mask of the points a segmenter could use (finite
        ones); the others are left out like points without truth.

    A segment belongs to a part (or to the table and background) holding more
    than half of its points; a part is over-segmented when two or more segments
    belong to it, a segment that belongs to the background is a false object,
    and a segment holding more than half of each of two or more parts
    under-segments them.
    """
    parts, has_truth = truth_parts(truth, convention)
    predicted = _labels(predicted, "predicted")
    if parts.shape != predicted.shape:
        raise ValueError(f"label arrays differ in length: {parts.size} vs {predicted.size}")
    if valid is not None:
        valid = np.asarray(valid, dtype=bool).reshape(-1)
        if valid.shape != parts.shape:
            raise ValueError(f"valid has {valid.size} entries for {parts.size} points")
        has_truth &= valid
    min_part_points, iou = check_scoring(convention, min_part_points, iou)
    parts, predicted = parts[has_truth], predicted[has_truth]

    matches = match_objects(parts, predicted)
    scored = tuple(m for m in matches if m.truth_size >= min_part_points)
    part_sizes = {m.truth_id: m.truth_size for m in scored}

    # Contingency of truth classes (-1 first: table and background) by segments.
    in_segment = predicted >= 0
    segment_ids, segment_index = np.unique(predicted[in_segment], return_inverse=True)
    class_ids, class_index = np.unique(parts[in_segment], return_inverse=True)
    table = np.zeros((class_ids.size, segment_ids.size), dtype=np.int64)
    np.add.at(table, (class_index, segment_index), 1)

    owners = [
        int(class_ids[column.argmax()]) if 2 * column.max() > column.sum() else None
        for column in table.T
    ]
    owned = [owner for owner in owners if owner in part_sizes]
    holds_most = 2 * table > np.array([part_sizes.get(int(c), np.inf) for c in class_ids])[:, None]
    ari = None
    if (parts >= 0).any() or in_segment.any():
        ari = segmentation_ari(parts, predicted)
    return SegmentationScore(
        parts=scored,
        iou_threshold=iou,
        n_segments=int(segment_ids.size),
        n_small_parts=len(matches) - len(scored),
        over_segmented=tuple(sorted({p for p in owned if owned.count(p) > 1})),
        under_segmented=tuple(int(s) for s in segment_ids[holds_most.sum(axis=0) > 1]),
        false_objects=tuple(int(s) for s, o in zip(segment_ids, owners) if o == -1),
        ari=ari,
    )
