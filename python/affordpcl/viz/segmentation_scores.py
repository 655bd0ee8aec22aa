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
    shape : (H, W) of an organized cloud; otherwise `points` (N, 3) are drawn
    from above. rgb : optional (H, W, 3) uint8 camera image, with shape.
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
    if rgb is not None and shape is not None:
        panels.insert(0, ("camera image", np.asarray(rgb).reshape(-1, 3) / 255.0))

    plt = pyplot()
    figure, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4.8), squeeze=False)
    for axis, (name, image) in zip(axes[0], panels):
        if shape is not None:
            axis.imshow(image.reshape(*shape, 3))
        else:
            finite = np.isfinite(points).all(axis=1)
            axis.scatter(points[finite, 0], points[finite, 1], s=0.2, c=image[finite])
            axis.invert_yaxis()
            axis.set_aspect("equal")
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
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)
