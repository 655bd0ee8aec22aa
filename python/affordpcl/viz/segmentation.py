"""PNG figures of what the pipeline saw: the camera image, the segments, the truth."""

from __future__ import annotations

import numpy as np

from ._backend import pyplot


def segment_colors(labels: np.ndarray, seed: int = 0) -> np.ndarray:
    """RGB in [0, 1] per label: distinct colours for labels >= 0, grey for planes (-2),
    black else."""
    labels = np.asarray(labels)
    out = np.zeros(labels.shape + (3,))
    out[labels == -2] = 0.55
    ids = np.unique(labels[labels >= 0])
    palette = np.random.default_rng(seed).uniform(0.25, 1.0, size=(max(len(ids), 1), 3))
    for k, label in enumerate(ids):
        out[labels == label] = palette[k]
    return out


def plot_segmentation(
    path, labels, *, shape=None, points=None, rgb=None, truth=None, titles=None, numbered=False
) -> None:
    """Write a PNG of the segment labels, with the camera image and the truth beside them.

    labels : per-point labels as `Segmentation.labels` gives them (flat).
    shape : (H, W) of an organized cloud: panels are drawn as images. Otherwise
        `points` (N, 3) are drawn as a top-down scatter (x right, y down).
    rgb : optional (H, W, 3) uint8 camera image; truth : optional flat labels.
    numbered : write each segment's label at its median pixel (or point), so that the
        picture can be read against a printed table of the segments.
    """
    plt = pyplot()
    panels = [("camera image", rgb)] if rgb is not None else []
    labels = np.asarray(labels)
    panels.append(("segments (grey: planes)", labels))
    if truth is not None:
        panels.append(("ground truth", np.asarray(truth)))
    if titles:
        panels = [(t, p) for t, (_, p) in zip(titles, panels)]
    figure, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4.5), squeeze=False)
    for axis, (title, data) in zip(axes[0], panels):
        if data is rgb:
            axis.imshow(rgb)
        elif shape is not None:
            axis.imshow(segment_colors(data.reshape(shape)))
        else:
            finite = np.isfinite(points).all(axis=1)
            axis.scatter(
                points[finite, 0], points[finite, 1], s=0.2, c=segment_colors(data[finite])
            )
            axis.invert_yaxis()
            axis.set_aspect("equal")
        if numbered and data is labels:
            _number_segments(axis, data, shape, points)
        axis.set_title(title)
        axis.set_xticks([])
        axis.set_yticks([])
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _number_segments(axis, labels, shape, points) -> None:
    """Each segment's label at the median of its pixels (organized) or of its (x, y)."""
    for label in np.unique(labels[labels >= 0]):
        where = np.flatnonzero(labels == label)
        if shape is not None:
            rows, cols = np.divmod(where, shape[1])
            x, y = np.median(cols), np.median(rows)
        else:
            x, y = np.median(points[where, :2], axis=0)
        axis.text(
            x,
            y,
            str(label),
            color="black",
            fontsize=9,
            ha="center",
            va="center",
            bbox={"facecolor": "white", "alpha": 0.7, "pad": 1, "linewidth": 0},
        )
