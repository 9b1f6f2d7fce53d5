"""segment(): the table and the objects on it."""

import numpy as np

from . import _sqgrasp
from ._options import merge_options

__all__ = ["segment", "labels_per_source_point"]


def segment(cloud, options=None, sensor_origin=None, **kwargs):
    """Finds the table and the objects on it, as `sqgrasp segment` does.

    cloud: a PointCloud, an (N, 3) array or an organised (H, W, 3) array, metres,
    in the sensor's frame. options: a SegmentationOptions; keyword arguments set
    single options (e.g. mode="euclidean"). sensor_origin: (3,) overrides the
    cloud's. Returns a Segmentation whose `labels` has one entry per cloud point
    (for an (H, W, 3) array input: per finite pixel, in row-major order;
    labels_per_source_point(seg.labels, array) spreads them on the (H, W) grid). Raises ValueError for bad input.
    """
    opts = merge_options(_sqgrasp.SegmentationOptions, options, kwargs, "options")
    return _sqgrasp._segment(cloud, opts, sensor_origin)


def labels_per_source_point(labels, cloud):
    """Per-point labels spread over the cloud's source, 0 where it has no point.

    cloud: the PointCloud the labels are for ((H, W) result when organised,
    (num_source_points,) otherwise), or the (H, W, 3) array given to segment()
    ((H, W) result: 0 on its non-finite pixels), or an (N, 3) array (the labels
    as they are). Raises ValueError when the label count does not match.
    """
    if isinstance(cloud, _sqgrasp.PointCloud):
        return _sqgrasp._labels_per_source_point(labels, cloud)
    labels = np.asarray(labels)
    array = np.asarray(cloud)
    if array.ndim == 3 and array.shape[2] == 3:
        finite = np.isfinite(array).all(axis=2).ravel()
        if labels.shape != (int(finite.sum()),):
            raise ValueError(f"labels has shape {labels.shape} for {int(finite.sum())} finite "
                             f"pixels of the {array.shape[0]} x {array.shape[1]} grid; pass "
                             "segment(array).labels")
        out = np.zeros(finite.size, dtype=np.uint32)
        out[finite] = labels
        return out.reshape(array.shape[:2])
    if array.ndim == 2 and array.shape[1] == 3:
        if labels.shape != (array.shape[0],):
            raise ValueError(f"labels has shape {labels.shape} for {array.shape[0]} points")
        return labels.astype(np.uint32)
    raise ValueError(f"cloud must be a PointCloud, an (N, 3) or an (H, W, 3) array; got "
                     f"shape {array.shape}")
