"""PNG figures of an evaluation: paper 1's Fig. 3 ROC curves, what limits accuracy, and the
ROC of S as a replacement score (`plot_replacement_roc`).

* `plot_roc`: one scenario's pooled ROC, each run in grey, the threshold-averaged
  mean in black with 10 thresholds marked on it (as Fig. 3 numbers them), AUC
  mean +- sd over runs in the title.
* `plot_affordance_rocs`: the same per affordance, one panel each (panels of
  affordances whose AUC is undefined on this test set say so).
* `plot_confusion`: left, the mean confidence of each test category per
  affordance with the ground truth outlined (which labels are missed or
  invented); right, which family's label set each category's predictions equal
  (which families get confused).
"""

from __future__ import annotations

import os
import re

import numpy as np

from ..viz._backend import pyplot

_MARKED_THRESHOLDS = np.linspace(0.0, 0.9, 10)


def _short_family(name: str, keep: int = 3) -> str:
    """'a/b/c/d/e' -> 'a/b/c +2': long family names would crowd the axis."""
    parts = name.split("/")
    return name if len(parts) <= keep else "/".join(parts[:keep]) + f" +{len(parts) - keep}"


def _draw_roc(axis, averaged, title: str, *, mark_thresholds: bool = True) -> None:
    for run in averaged.runs:
        axis.plot(run.fpr, run.tpr, color="0.75", linewidth=0.8)
    mean = averaged.mean
    axis.plot(mean.fpr, mean.tpr, color="black", linewidth=1.8)
    if mark_thresholds:
        labelled = []
        for tau in _MARKED_THRESHOLDS:
            k = int(np.argmin(np.abs(mean.thresholds - tau)))
            point = np.array([mean.fpr[k], mean.tpr[k]])
            axis.plot(*point, ".", color="tab:red", markersize=4)
            # Thresholds at (nearly) one point of the curve get one label, the lowest.
            if all(np.abs(point - p).max() > 0.03 for p in labelled):
                axis.annotate(
                    f"{mean.thresholds[k]:.1f}",
                    point,
                    fontsize=7,
                    color="tab:red",
                    xytext=(3, -9),
                    textcoords="offset points",
                )
                labelled.append(point)
    axis.plot([0, 1], [0, 1], ":", color="0.5", linewidth=0.8)
    axis.set_xlim(0, 1)
    axis.set_ylim(0, 1.02)
    axis.set_title(f"{title}\nAUC {averaged.auc_mean:.3f} ± {averaged.auc_sd:.3f}", fontsize=9)


def plot_roc(path, result) -> None:
    """Write the pooled ROC curves of one EvaluationResult to `path` (PNG)."""
    plt = pyplot()
    figure, axis = plt.subplots(figsize=(4.8, 4.6))
    _draw_roc(axis, result.roc, f"{result.name} ({result.runs} runs)")
    axis.set_xlabel("false positive rate")
    axis.set_ylabel("true positive rate")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def plot_affordance_rocs(path, result) -> None:
    """Write one ROC panel per affordance (threshold-averaged over runs) to `path`."""
    plt = pyplot()
    columns = 4
    rows = -(-len(result.affordances) // columns)
    figure, axes = plt.subplots(rows, columns, figsize=(3.0 * columns, 2.9 * rows), squeeze=False)
    for axis, name in zip(axes.flat, result.affordances):
        if name in result.affordance_roc:
            _draw_roc(axis, result.affordance_roc[name], name, mark_thresholds=False)
        else:
            axis.text(
                0.5,
                0.5,
                "AUC undefined:\nthe test set lacks\none of the classes",
                ha="center",
                va="center",
                fontsize=8,
            )
            axis.set_title(name, fontsize=9)
        axis.tick_params(labelsize=7)
    for axis in axes.flat[len(result.affordances) :]:
        axis.axis("off")
    figure.suptitle(f"{result.name}: ROC per affordance", fontsize=10)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def plot_confusion(path, result) -> None:
    """Write the per-category confidence heat map and the family confusion to `path`."""
    plt = pyplot()
    categories = sorted(set(map(str, result.categories)))
    mean = np.array(
        [result.confidences[:, result.categories == c].mean(axis=(0, 1)) for c in categories]
    )
    truth = np.array([result.Y[result.categories == c].mean(axis=0) for c in categories])
    rows, columns, fractions = result.family_confusion
    height = 2.4 + 0.3 * len(categories)
    figure, (left, right) = plt.subplots(
        1,
        2,
        figsize=(6.5 + 0.45 * len(columns), height),
        gridspec_kw={"width_ratios": [len(result.affordances), max(len(columns), 2)]},
    )
    left.imshow(mean, vmin=0, vmax=1, cmap="viridis", aspect="auto")
    for i, j in zip(*np.nonzero(truth >= 0.5)):  # ground truth of the category's majority
        left.add_patch(
            plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="white", linewidth=1.5)
        )
    left.set_xticks(
        range(len(result.affordances)), result.affordances, rotation=60, ha="right", fontsize=7
    )
    left.set_yticks(range(len(categories)), categories, fontsize=7)
    left.set_title("mean confidence (outlined: ground truth)", fontsize=9)
    right.imshow(fractions, vmin=0, vmax=1, cmap="Greys", aspect="auto")
    for i, j in zip(*np.nonzero(fractions >= 0.05)):
        right.text(
            j,
            i,
            f"{fractions[i, j]:.2f}",
            ha="center",
            va="center",
            fontsize=6,
            color="white" if fractions[i, j] > 0.5 else "black",
        )
    right.set_xticks(
        range(len(columns)),
        [_short_family(c) for c in columns],
        rotation=60,
        ha="right",
        fontsize=7,
    )
    right.set_yticks(range(len(rows)), rows, fontsize=7)
    right.set_title("predicted set is that of", fontsize=9)
    figure.suptitle(f"{result.name}: what limits accuracy", fontsize=10)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def plot_reliability(path, result) -> None:
    """Write the reliability diagram of one EvaluationResult's confidences (PNG): fraction of
    pairs with the affordance against mean confidence per bin, bar widths the bins, the
    pair count per bin below."""
    plt = pyplot()
    table = result.calibration
    figure, (axis, counts) = plt.subplots(
        2, 1, figsize=(4.8, 5.6), sharex=True, gridspec_kw={"height_ratios": [3, 1]}
    )
    filled = table.counts > 0
    centres = 0.5 * (table.edges[:-1] + table.edges[1:])
    width = np.diff(table.edges)
    axis.bar(centres[filled], table.fraction_positive[filled], width[filled] * 0.9, color="C0")
    axis.plot(table.mean_confidence[filled], table.fraction_positive[filled], "o", color="C1")
    axis.plot([0, 1], [0, 1], ":", color="0.5", linewidth=0.8)
    axis.set_ylim(0, 1)
    axis.set_ylabel("fraction with the affordance")
    axis.set_title(f"{result.name}: reliability, ECE {table.ece:.3f}", fontsize=9)
    counts.bar(centres, table.counts, width * 0.9, color="0.6")
    counts.set_yscale("log")
    counts.set_xlabel("confidence")
    counts.set_ylabel("pairs")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _file_stem(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.+-]+", "_", name).strip("_") or "scenario"


def write_plots(directory, results: dict) -> list:
    """All figures of a scenario comparison into `directory` (created); the paths written."""
    os.makedirs(directory, exist_ok=True)
    written = []
    for name, result in results.items():
        stem = os.path.join(directory, _file_stem(name))
        for suffix, plot in (
            ("roc", plot_roc),
            ("roc_per_affordance", plot_affordance_rocs),
            ("confusion", plot_confusion),
            ("reliability", plot_reliability),
        ):
            path = f"{stem}_{suffix}.png"
            plot(path, result)
            written.append(path)
    return written


def plot_replacement_roc(path, evaluation) -> None:
    """Write the ROC of S as a replacement score (valid candidates against the others), one
    curve per need and all pooled, to `path` (PNG). S in [-1, 1] is swept at 201 thresholds."""
    from .roc import roc_curve

    plt = pyplot()
    figure, axis = plt.subplots(figsize=(4.8, 4.6))
    thresholds = np.linspace(0.0, 1.0, 201)
    for need in [n.name for n in evaluation.needs if evaluation.of(n.name)] + [None]:
        truth, scores = evaluation.similarity_scores(need)
        auc = evaluation.similarity_auc(need)
        if auc is None:
            continue
        curve = roc_curve(truth, (scores + 1) / 2, thresholds)
        axis.plot(
            curve.fpr,
            curve.tpr,
            linewidth=2.2 if need is None else 1.2,
            color="black" if need is None else None,
            label=f"{need or 'all needs'} (AUC {auc:.2f})",
        )
    axis.plot([0, 1], [0, 1], ":", color="0.5", linewidth=0.8)
    axis.set_xlim(0, 1)
    axis.set_ylim(0, 1.02)
    axis.set_xlabel("false positive rate")
    axis.set_ylabel("true positive rate")
    axis.set_title("S as the replacement score", fontsize=10)
    axis.legend(fontsize=8, loc="lower right")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
