"""sqgrasp: antipodal grasps on superquadrics fitted to one depth view.

numpy in, grasps out (docs/python.md). Units are metres and radians; poses
are 4 x 4 homogeneous float64 arrays; clouds are in the sensor's frame
(x right, y down, z forward) unless a function says otherwise.
"""

from . import _sqgrasp
from ._sqgrasp import (  # noqa: F401  (the public API)
    BACKGROUND_LABEL,
    FIRST_OBJECT_LABEL,
    TABLE_LABEL,
    CropBox,
    DepthIntrinsics,
    PinholeCamera,
    Plane,
    PointCloud,
    SceneObject,
    Segmentation,
    SegmentationOptions,
    TableEstimate,
    labels_per_source_point,
    read_depth_image,
    read_depth_intrinsics,
    read_point_cloud,
)

__version__ = _sqgrasp.__version__


def _options(cls, options, kwargs, name):
    """An options object: `options` (or the defaults) with `kwargs` applied."""
    if options is None:
        return cls(**kwargs)
    if not isinstance(options, cls):
        raise TypeError(f"{name} must be a {cls.__name__}, got {type(options).__name__}")
    if kwargs:
        merged = cls()
        for key in dir(options):
            if not key.startswith("_") and not callable(getattr(options, key)):
                setattr(merged, key, getattr(options, key))
        for key, value in kwargs.items():
            if not hasattr(merged, key) or key.startswith("_"):
                cls(**{key: value})  # raises TypeError naming the known options
            setattr(merged, key, value)
        return merged
    return options


def segment(cloud, options=None, sensor_origin=None, **kwargs):
    """Finds the table and the objects on it, as `sqgrasp segment` does.

    cloud: a PointCloud, an (N, 3) array or an organised (H, W, 3) array, metres,
    in the sensor's frame. options: a SegmentationOptions; keyword arguments set
    single options (e.g. mode="euclidean"). sensor_origin: (3,) overrides the
    cloud's. Returns a Segmentation whose `labels` has one entry per cloud point
    (for an (H, W, 3) array input: per finite point; labels_per_source_point()
    spreads them on the grid). Raises ValueError for bad input.
    """
    opts = _options(SegmentationOptions, options, kwargs, "options")
    return _sqgrasp._segment(cloud, opts, sensor_origin)
