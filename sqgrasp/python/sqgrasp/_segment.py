"""segment(): the table and the objects on it."""

from . import _sqgrasp
from ._options import merge_options

__all__ = ["segment"]


def segment(cloud, options=None, sensor_origin=None, **kwargs):
    """Finds the table and the objects on it, as `sqgrasp segment` does.

    cloud: a PointCloud, an (N, 3) array or an organised (H, W, 3) array, metres,
    in the sensor's frame. options: a SegmentationOptions; keyword arguments set
    single options (e.g. mode="euclidean"). sensor_origin: (3,) overrides the
    cloud's. Returns a Segmentation whose `labels` has one entry per cloud point
    (for an (H, W, 3) array input: per finite point; labels_per_source_point()
    spreads them on the grid). Raises ValueError for bad input.
    """
    opts = merge_options(_sqgrasp.SegmentationOptions, options, kwargs, "options")
    return _sqgrasp._segment(cloud, opts, sensor_origin)
