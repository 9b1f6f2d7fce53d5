"""fit_superquadric(): one object's points to a superquadric."""

from . import _sqgrasp
from ._options import merge_options

__all__ = ["fit_superquadric"]


def fit_superquadric(points, options=None, **kwargs):
    """Fits a superquadric to one object's points, as `sqgrasp fit` does.

    points: an (N, 3) array (read in place when C-contiguous float64) or a
    PointCloud, metres, in any frame; non-finite rows are skipped. options: a
    FitOptions; keyword arguments set single options (e.g. mirror="none",
    table=sqgrasp.Plane(...), sensor_origin=(0, 0, 0)), in the points' frame.
    Returns a FitResult: `.superquadric` in the points' frame, `.summary`, and
    `.ok` (False when the solver found no valid start; summary.message says
    why). Raises ValueError for invalid options, fewer than 10 finite points,
    or collinear points. The GIL is released while fitting.
    """
    opts = merge_options(_sqgrasp.FitOptions, options, kwargs, "options")
    if isinstance(points, _sqgrasp.PointCloud):
        points = points.points
    return _sqgrasp._fit_superquadric(points, opts)
