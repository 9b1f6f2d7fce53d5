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
    FitOptions,
    FitResult,
    FitSummary,
    GraspOptions,
    GripperSpec,
    PinholeCamera,
    PlanResult,
    Plane,
    PlannerOptions,
    PointCloud,
    SceneObject,
    SceneOptions,
    SceneResult,
    Segmentation,
    SegmentationOptions,
    Superquadric,
    TableEstimate,
    gripper_bodies,
    gripper_preset,
    gripper_preset_names,
    load_gripper,
    parse_gripper_yaml,
    read_depth_image,
    read_depth_intrinsics,
    read_point_cloud,
)

__version__ = _sqgrasp.__version__

# The Python-side wrappers of each part of the library, one private module
# each (their __all__ lists what they add to the package).
from ._segment import *  # noqa: E402,F401,F403
from ._fitting import *  # noqa: E402,F401,F403
from ._plan import *  # noqa: E402,F401,F403
from ._robot import *  # noqa: E402,F401,F403
from . import sim  # noqa: E402,F401  (the simulator as an environment: sqgrasp.sim)
