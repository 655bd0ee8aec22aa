"""Which segments are plausible objects: the rule segmentation and replacement apply.

A segmentation returns every cluster that survived plane removal. Some are not
objects a robot could use: fragments of a partly seen object, strips of the
table's edge, the wall or the floor behind the table, objects cut by the image
border (their shape, and so their descriptor, is incomplete). Predictions on
them are unreliable in a way the confidences do not show.

One rule, two strictnesses (docs/algorithms.md, "Plausible objects"):
`perception.segment_objects` drops what is no object at all with
`SEGMENTATION_RULE` (fragments, table edges and pieces, background, anything
below the table), and keeps the rest, even a part of an occluded object that
floats above the table or a knife lying flat on it; `affordpcl.replacement` checks the default
`ObjectRule()`, which also refuses segments cut by the image border or not
standing on the table (their shape is incomplete), reports them and never
chooses one.

The rule (docs/architecture.md, "Plausible objects"), in the order checked:

1. at least `min_points` points;
2. a largest extent between `min_size` and `max_size` (graspable kitchen
   objects; a table edge or a wall is longer);
3. in an organized cloud, no point within `border_margin` pixels of the image
   border;
4. when a support plane was removed (the plane with the most inliers): the
   segment is on the sensor's side of the plane, it reaches `min_height` above
   it (else it is a table fragment; 0 accepts flat objects), and (unless
   `max_support_gap` is None) it stands on it: its lowest points lie within
   `max_support_gap` of the plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# numpy is imported in the functions that use it: the command line's parsers read
# SEGMENTATION_RULE's bounds, and `affordpcl --help` should not wait for numpy.

__all__ = ["SEGMENTATION_RULE", "ObjectRule"]

#: Quantile of the plane distances taken as a segment's lowest point: robust to
#: the few mixed pixels at depth edges that fall below the table.
_LOWEST_QUANTILE = 0.02


@dataclass(frozen=True)
class ObjectRule:
    """Bounds of a plausible tabletop object (lengths in metres).

    Parameters
    ----------
    min_points : int, default 200
        Fewer points are a fragment (and too few for a reliable descriptor).
    min_size, max_size : float, default 0.03 and 0.6
        Bounds of the largest principal extent.
    border_margin : int, default 2
        Pixels of an organized cloud's border that an object must not touch.
    max_support_gap : float or None, default 0.04
        Largest height of a segment's lowest points above the support plane;
        None accepts segments at any height above it (stacked and occluded objects).
    min_height : float, default 0.01
        A segment whose highest point is lower above the support plane is a
        piece of the table surface.
    """

    min_points: int = 200
    min_size: float = 0.03
    max_size: float = 0.6
    border_margin: int = 2
    max_support_gap: float | None = 0.04
    min_height: float = 0.01

    def __post_init__(self):
        if (
            isinstance(self.min_points, bool)
            or int(self.min_points) != self.min_points
            or self.min_points < 1
        ):
            raise ValueError(f"min_points must be a positive integer, got {self.min_points!r}")
        if (
            isinstance(self.border_margin, bool)
            or int(self.border_margin) != self.border_margin
            or self.border_margin < 0
        ):
            raise ValueError(f"border_margin must be an integer >= 0, got {self.border_margin!r}")
        for name in ("min_size", "max_size", "max_support_gap", "min_height"):
            value = getattr(self, name)
            if value is None and name == "max_support_gap":
                continue
            if not math.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a finite length >= 0, got {value!r}")
        if self.min_size >= self.max_size:
            raise ValueError(f"min_size ({self.min_size}) must be below max_size ({self.max_size})")

    def reason(self, obj, *, planes=(), image_shape=None) -> str | None:
        """Why the segment `obj` (a `perception.SegmentedObject`) is not a plausible object,
        or None when it is. `planes` are the segmentation's removed planes; `image_shape`
        (H, W) of an organized input cloud enables the border check."""
        n = len(obj.indices)
        if n < self.min_points:
            return f"fragment: {n} points (fewer than {self.min_points})"
        size = float(obj.extent[0])
        if size < self.min_size:
            return f"too small: {100 * size:.1f} cm across"
        if size > self.max_size:
            return f"too large for an object: {100 * size:.0f} cm across (table edge or background)"
        if image_shape is not None and self._touches_border(obj.indices, image_shape):
            return "cut by the image border"
        support = _support_plane(planes)
        return None if support is None else self._support_reason(obj.points, support)

    def _touches_border(self, indices, image_shape) -> bool:
        import numpy as np

        height, width = image_shape
        rows, cols = np.divmod(np.asarray(indices), width)
        m = self.border_margin
        return bool(np.any((rows < m) | (rows >= height - m) | (cols < m) | (cols >= width - m)))

    def _support_reason(self, points, plane) -> str | None:
        import numpy as np

        heights = np.asarray(points, dtype=np.float64) @ plane[:3] + plane[3]
        lowest = float(np.quantile(heights, _LOWEST_QUANTILE))
        if np.median(heights) < 0:
            return "below the support plane (floor or background)"
        if self.max_support_gap is not None and lowest > self.max_support_gap:
            return f"not standing on the support plane ({100 * lowest:.0f} cm above it)"
        if float(heights.max()) < self.min_height:
            return "flat in the support plane (a piece of the table)"
        return None


#: What `perception.segment_objects` keeps by default: the rule without the checks
#: that only an intact, standing object passes (border, support gap), and without
#: the flatness check, which would drop a knife lying on the table (table pieces
#: lie below the plane and fail the median check). 100 points is the clustering's
#: own minimum.
SEGMENTATION_RULE = ObjectRule(min_points=100, max_support_gap=None, min_height=0.0)


def _support_plane(planes):
    """(a, b, c, d), unit normal towards the sensor (the origin), of the plane with the most
    inliers; None without planes."""
    if not planes:
        return None
    import numpy as np

    plane = max(planes, key=lambda p: len(p.inliers))
    coefficients = np.asarray(plane.coefficients, dtype=np.float64)
    coefficients = coefficients / np.linalg.norm(coefficients[:3])
    return coefficients if coefficients[3] >= 0 else -coefficients
