"""PNG figures of what the pipeline saw and decided: segments (and their scores), and
replacements (Fig. 4)."""

from .replacement import plot_replacement
from .segmentation import plot_segmentation, segment_colors
from .segmentation_scores import plot_segmentation_score

__all__ = ["plot_replacement", "plot_segmentation", "plot_segmentation_score", "segment_colors"]
