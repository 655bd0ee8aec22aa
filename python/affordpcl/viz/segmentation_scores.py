"""PNG of a scored segmentation: camera image | ground truth | segments."""

from __future__ import annotations

import numpy as np

from ._backend import pyplot
from .segmentation import segment_colors


def plot_segmentation_score(
    path, score, parts, has_truth, predicted, *, shape=None, points=None, rgb=None, title=None
) -> None:
    """Write the camera image, the truth and the segments side by side.

    score : the frame's `evaluate.SegmentationScore`; parts, has_truth : flat
    arrays of `evaluate.segmentation.truth_parts`; predicted : flat segment
    labels (-2 planes). A found part and the segment that found it share one
    colour, so a mismatch of colours is a part missed, split or merged; grey is
    table and background (truth) or planes (segments), black no truth or no object.
    shape : (H, W) of an organized cloud, drawn as images; otherwise `points`
    (N, 3) are projected along z. rgb : optional uint8 colours of the points.
    """
    parts, predicted = np.asarray(parts), np.asarray(predicted)
    truth = np.where(has_truth, np.where(parts >= 0, parts, -2), -1)
    # Segments that found a part take the part's id; the others ids above every part's.
    shown = np.where(predicted >= 0, predicted + parts.max(initial=0) + 1, predicted)
    for match in score.parts:
        if match.iou >= score.iou_threshold:
            shown[predicted == match.predicted_id] = match.truth_id
    colors = segment_colors(np.concatenate([truth, shown]))
    panels = [("ground truth (grey: table)", colors[: truth.size])]
    panels.append(("segments (grey: planes)", colors[truth.size :]))
    if rgb is not None:
        panels.insert(0, ("camera image", np.asarray(rgb).reshape(-1, 3) / 255.0))

    if shape is None:
        panels = [(name, _top_down(points, image)) for name, image in panels]
    else:
        panels = [(name, image.reshape(*shape, 3)) for name, image in panels]

    plt = pyplot()
    figure, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4.8), squeeze=False)
    for axis, (name, image) in zip(axes[0], panels):
        axis.imshow(image, interpolation="nearest")
        axis.set_title(name)
        axis.set_xticks([])
        axis.set_yticks([])
    mean_iou = score.mean_best_iou
    ari = score.ari
    figure.suptitle(
        f"{title + ': ' if title else ''}{len(score.found)}/{len(score.parts)} parts found, "
        f"mean best IoU {'-' if mean_iou is None else f'{mean_iou:.2f}'}, "
        f"{len(score.over_segmented)} split, {len(score.under_segmented)} merged, "
        f"{len(score.false_objects)} false, ARI {'-' if ari is None else f'{ari:.2f}'}"
    )
    # Fixed margins: tight_layout would draw the figure twice, doubling the time per frame.
    figure.subplots_adjust(left=0.01, right=0.99, bottom=0.02, top=0.86, wspace=0.04)
    figure.savefig(path, dpi=90)
    plt.close(figure)


def _top_down(points, colors, width: int = 640) -> np.ndarray:
    """The points projected along z (x right, y down: a camera-frame cloud as the camera
    sees it, orthographically) into an image `width` pixels wide, black where no point
    falls; where several do, one of them shows. An image, because a scatter plot of 10^5
    points takes seconds."""
    points = np.asarray(points).reshape(-1, 3)
    finite = np.isfinite(points).all(axis=1)
    xy, colors = points[finite, :2], colors[finite]
    if not len(xy):
        return np.zeros((1, width, 3))
    scale = (width - 1) / max(float(np.ptp(xy[:, 0])), 1e-9)
    column, row = np.floor((xy - xy.min(axis=0)) * scale).astype(np.int64).T
    image = np.zeros((row.max() + 1, width, 3))
    image[row, column] = colors
    return image
