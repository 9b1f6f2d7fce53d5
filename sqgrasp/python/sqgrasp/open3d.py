"""Open3D interop (docs/python.md): clouds both ways, and geometries to draw.

Needs Open3D (Debian: python3-open3d); `import sqgrasp` never imports it, only
`import sqgrasp.open3d` does. Nothing here opens a window: pass the returned
geometries to open3d.visualization.draw_geometries() yourself.

  from_open3d(pcd, sensor_origin=None)        -> sqgrasp.PointCloud
  to_open3d(cloud)                            -> open3d.geometry.PointCloud
  superquadric_mesh(sq, n_eta, n_omega, color) -> open3d.geometry.TriangleMesh
  gripper_line_set(gripper, X_WG, width_m, color) -> open3d.geometry.LineSet
  plan_geometries(result, top=5, cloud=None)  -> list of geometries
"""

import numpy as np

try:
    import open3d as _o3d
except ImportError as _error:  # pragma: no cover - exercised in a subprocess
    raise ImportError(
        "sqgrasp.open3d needs Open3D, which is not installed for this Python: install "
        "python3-open3d (apt-get install python3-open3d) and use /usr/bin/python3. "
        "The rest of sqgrasp works without it."
    ) from _error

from . import _sqgrasp

__all__ = [
    "from_open3d",
    "to_open3d",
    "superquadric_mesh",
    "gripper_line_set",
    "plan_geometries",
]

# Colours (RGB in [0, 1]) of the objects' meshes, cycled; the best grasp is
# drawn green, the others orange.
_OBJECT_COLORS = (
    (0.12, 0.47, 0.71),
    (0.17, 0.63, 0.17),
    (0.84, 0.15, 0.16),
    (0.58, 0.40, 0.74),
    (0.55, 0.34, 0.29),
    (0.89, 0.47, 0.76),
    (0.50, 0.50, 0.50),
    (0.74, 0.74, 0.13),
)
_BEST_GRASP_COLOR = (0.0, 0.8, 0.0)
_OTHER_GRASP_COLOR = (1.0, 0.5, 0.0)

# The 12 edges of a box whose 8 corners are numbered by the bits (x, y, z) of
# the corner index (bit set: the + side).
_BOX_EDGES = np.array(
    [[0, 1], [2, 3], [4, 5], [6, 7],  # along x
     [0, 2], [1, 3], [4, 6], [5, 7],  # along y
     [0, 4], [1, 5], [2, 6], [3, 7]],  # along z
    dtype=np.int32,
)
_CORNER_SIGNS = np.array(
    [[1 if i & 1 else -1, 1 if i & 2 else -1, 1 if i & 4 else -1] for i in range(8)],
    dtype=np.float64,
)


def _color(value, what):
    rgb = np.asarray(value, dtype=np.float64).reshape(-1)
    if rgb.shape != (3,) or not np.all(np.isfinite(rgb)) or rgb.min() < 0 or rgb.max() > 1:
        raise ValueError(f"{what} must be (r, g, b) in [0, 1]; got {value!r}.")
    return rgb


def _pose(X, what):
    """X as a checked 4 x 4 rigid transform (float64)."""
    M = np.asarray(X, dtype=np.float64)
    if M.shape != (4, 4):
        raise ValueError(f"{what} must be a 4 x 4 homogeneous pose; got shape {M.shape}.")
    R = M[:3, :3]
    if (not np.all(np.isfinite(M))
            or np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0
            or np.abs(M[3] - [0, 0, 0, 1]).max() > 1e-12):
        raise ValueError(
            f"{what} is not a rigid transform (rotation block orthonormal with determinant "
            f"+1 to 1e-6, last row 0 0 0 1); pass a homogeneous 4 x 4 pose in metres.")
    return M


def from_open3d(pcd, sensor_origin=None):
    """An sqgrasp.PointCloud from an open3d.geometry.PointCloud.

    The points are copied (metres, in the sensor's frame as the pipeline expects:
    x right, y down, z forward); its colours, when it has them, become 8-bit RGB.
    Non-finite points (Open3D keeps them for invalid depth) are dropped.
    sensor_origin: (3,) the sensor's origin in the cloud's frame (default zero).
    Raises ValueError for a cloud without any finite point.
    """
    if not isinstance(pcd, _o3d.geometry.PointCloud):
        raise TypeError(f"pcd must be an open3d.geometry.PointCloud, got {type(pcd).__name__}")
    points = np.asarray(pcd.points, dtype=np.float64).reshape(-1, 3)
    finite = np.all(np.isfinite(points), axis=1)
    colors = None
    if pcd.has_colors():
        rgb = np.asarray(pcd.colors, dtype=np.float64).reshape(-1, 3)[finite]
        colors = np.clip(np.rint(np.nan_to_num(rgb) * 255.0), 0, 255).astype(np.uint8)
    return _sqgrasp.PointCloud.from_points(
        np.ascontiguousarray(points[finite]), colors=colors, sensor_origin=sensor_origin)


def to_open3d(cloud):
    """An open3d.geometry.PointCloud from an sqgrasp.PointCloud (points and colours
    copied) or from an (N, 3) array of points in metres."""
    pcd = _o3d.geometry.PointCloud()
    if isinstance(cloud, _sqgrasp.PointCloud):
        points = cloud.points
        colors = cloud.colors
    else:
        points = np.asarray(cloud, dtype=np.float64)
        colors = None
        if points.ndim != 2 or points.shape[1] != 3:
            raise ValueError(
                f"cloud must be an sqgrasp.PointCloud or an (N, 3) array; got shape "
                f"{points.shape}.")
    # A writeable copy: Open3D refuses the cloud's read-only views.
    pcd.points = _o3d.utility.Vector3dVector(np.array(points, dtype=np.float64))
    if colors is not None:
        pcd.colors = _o3d.utility.Vector3dVector(colors.astype(np.float64) / 255.0)
    return pcd


def superquadric_mesh(sq, n_eta=32, n_omega=64, color=None):
    """An open3d.geometry.TriangleMesh of a Superquadric's surface (in its world
    frame), from Superquadric.mesh(n_eta, n_omega), with vertex normals;
    painted `color` (r, g, b in [0, 1]) when given."""
    if not isinstance(sq, _sqgrasp.Superquadric):
        raise TypeError(f"sq must be an sqgrasp.Superquadric, got {type(sq).__name__}")
    vertices, triangles = sq.mesh(n_eta, n_omega)
    mesh = _o3d.geometry.TriangleMesh(
        _o3d.utility.Vector3dVector(vertices), _o3d.utility.Vector3iVector(triangles))
    mesh.compute_vertex_normals()
    if color is not None:
        mesh.paint_uniform_color(_color(color, "color"))
    return mesh


def gripper_line_set(gripper, X_WG, width_m, color=(0.0, 0.0, 0.0)):
    """A slim outline of a gripper as an open3d.geometry.LineSet: the 12 edges of
    each finger's box, opened to width_m (from gripper_bodies()), a bridge joining
    the finger roots and a stem from it back along -z as deep as the palm (the
    approach direction), posed by the 4 x 4 X_WG (gripper frame G in the world).
    20 points (16 finger corners, then the bridge's ends, its middle and the
    palm's back) and 26 lines (24 finger edges, bridge, stem). Raises ValueError for a bad pose or width.
    """
    if not isinstance(gripper, _sqgrasp.GripperSpec):
        raise TypeError(f"gripper must be an sqgrasp.GripperSpec, got {type(gripper).__name__}")
    X = _pose(X_WG, "X_WG")
    centers, half_extents = _sqgrasp.gripper_bodies(gripper, float(width_m))
    points_G = []
    lines = []
    for body in range(2):  # the fingers
        lines.append(_BOX_EDGES + 8 * body)
        points_G.append(centers[body] + _CORNER_SIGNS * half_extents[body])
    root_z = centers[0, 2] - half_extents[0, 2]
    palm_back_z = centers[2, 2] - half_extents[2, 2]
    # Points 16-19: the left and right finger roots (the bridge), the bridge's
    # middle and the palm's back (the stem).
    points_G.append(np.array([[0.0, centers[0, 1], root_z],
                              [0.0, centers[1, 1], root_z],
                              [0.0, 0.0, root_z],
                              [0.0, 0.0, palm_back_z]]))
    lines.append(np.array([[16, 17], [18, 19]], dtype=np.int32))
    points_G = np.vstack(points_G)
    points_W = points_G @ X[:3, :3].T + X[:3, 3]
    lines = np.vstack(lines)
    line_set = _o3d.geometry.LineSet(
        _o3d.utility.Vector3dVector(points_W), _o3d.utility.Vector2iVector(lines))
    line_set.colors = _o3d.utility.Vector3dVector(np.tile(_color(color, "color"), (len(lines), 1)))
    return line_set


def plan_geometries(result, top=5, cloud=None):
    """Geometries that show a plan result: one coloured mesh per object that has
    a superquadric, and the `top` best-ranked grasps as gripper outlines (the best
    green, the rest orange), plus the cloud (a PointCloud or (N, 3) array) when
    given. `result` needs .objects (each with .superquadric, a Superquadric or
    None), .poses ((M, 4, 4), ranked), .widths ((M,)) and .gripper (GripperSpec).
    Returns a list to pass to open3d.visualization.draw_geometries().
    """
    if isinstance(top, bool) or not isinstance(top, (int, np.integer)) or top < 0:
        raise ValueError(f"top must be a whole number >= 0; got {top!r}.")
    geometries = []
    if cloud is not None:
        geometries.append(to_open3d(cloud))
    for index, obj in enumerate(result.objects):
        sq = getattr(obj, "superquadric", None)
        if sq is not None:
            geometries.append(
                superquadric_mesh(sq, color=_OBJECT_COLORS[index % len(_OBJECT_COLORS)]))
    poses = np.asarray(result.poses, dtype=np.float64).reshape(-1, 4, 4)
    widths = np.asarray(result.widths, dtype=np.float64).reshape(-1)
    if len(poses) != len(widths):
        raise ValueError(
            f"result has {len(poses)} poses but {len(widths)} widths; they must match.")
    for rank in range(min(int(top), len(poses))):
        color = _BEST_GRASP_COLOR if rank == 0 else _OTHER_GRASP_COLOR
        geometries.append(
            gripper_line_set(result.gripper, poses[rank], widths[rank], color=color))
    return geometries
