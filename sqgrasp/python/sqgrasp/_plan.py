"""Planner and fit_scene(): grasps on the objects of a scene."""

from . import _sqgrasp
from ._options import merge_options, set_option

__all__ = ["Planner", "PlanObject", "fit_scene"]


class PlanObject:
    """One scene object of a plan.

    id: its label (sqgrasp/1 object id, 2, 3, ...); num_points: its input points;
    superquadric: its model in the plan's output frame (a Superquadric, or None
    when it has none); fit: the fit result (None without a model); num_grasps:
    admissible grasps found before the cut to top_per_object; no_grasp_reason:
    why there is none ('' when there are grasps); num_skipped: hypotheses not
    tried because the grasp stage's time budget ran out; error: why it has no
    model.
    """

    __slots__ = ("id", "num_points", "superquadric", "fit", "num_grasps",
                 "no_grasp_reason", "num_hypotheses", "num_skipped", "error")

    def __init__(self, scene_object, planned, model):
        self.id = int(scene_object.label)
        self.num_points = scene_object.num_points
        self.superquadric = model
        self.fit = scene_object._fit if scene_object.fitted else None
        self.num_grasps = planned.num_grasps
        self.no_grasp_reason = planned.no_grasp_reason
        self.num_hypotheses = planned.num_hypotheses
        self.num_skipped = planned.num_skipped
        self.error = scene_object.error

    def __repr__(self):
        return (f"PlanObject(id={self.id}, num_points={self.num_points}, "
                f"num_grasps={self.num_grasps})")


def _objects(result):
    return [PlanObject(s, p, m) for s, p, m in
            zip(result._scene_objects, result._planned_objects, result._object_models)]


# The objects of a plan, built on first access.
_sqgrasp.PlanResult.objects = property(
    _objects, doc="The scene's objects (PlanObject), in segmentation order.")


def _resolve_gripper(gripper):
    if isinstance(gripper, str):
        return _sqgrasp.load_gripper(gripper)
    return gripper


class Planner:
    """sqgrasp's planner: segmentation, superquadric fits, antipodal grasps.

    Planner() has the CLI's defaults (`sqgrasp plan`: Franka hand, top 5 grasps
    per object, touching segmentation, normalized score). Keyword arguments:

      options         a PlannerOptions to start from (default: the CLI's)
      gripper         a preset name ('franka', 'robotiq-2f85', 'pr2'), a YAML
                      path, or a GripperSpec
      top_per_object  grasps kept per object, best first (0: all)
      friction        friction coefficient (contact normals within atan(mu))
      score           'normalized' or 'thesis'
      num_threads     threads for the objects (0: all cores)
      grasp_budget_ms wall-time budget of the grasp stage, ms (default 50;
                      0: none); hypotheses are tried best first and those not
                      started when it runs out are skipped
      segmentation    a SegmentationOptions
      robot           a Robot (or bundled name 'ur5', 'ur5e', 'panda', or a
                      robot YAML): keep only grasps the arm can execute
      robot_base      with robot: the base's 4 x 4 pose in the world frame (the
                      camera's frame when plan() gets no camera_pose)
      reach           with robot: a ReachabilityMap (or its path) for the same
                      arm; its RI enters the score

    Bad values raise ValueError with the CLI's message. plan() releases the GIL
    and may be called from several threads at once.
    """

    def __init__(self, options=None, *, gripper=None, top_per_object=None, friction=None,
                 score=None, num_threads=None, segmentation=None, robot=None,
                 robot_base=None, reach=None, grasp_budget_ms=None):
        opts = merge_options(_sqgrasp.PlannerOptions, options, {}, "options")
        if gripper is not None:
            set_option(opts, "gripper", _resolve_gripper(gripper), "Planner")
        if top_per_object is not None:
            set_option(opts, "top_per_object", top_per_object, "Planner")
            if opts.top_per_object < 0:
                raise ValueError(f"top_per_object is {top_per_object}, pass 0 (all) or the "
                                 "number of grasps to keep per object")
        if grasp_budget_ms is not None:
            set_option(opts, "grasp_budget_ms", grasp_budget_ms, "Planner")
        grasp = opts.grasp
        if friction is not None:
            set_option(grasp, "friction_coefficient", friction, "Planner: friction")
        if score is not None:
            set_option(grasp, "formula", score, "Planner: score")
        opts.grasp = grasp
        scene = opts.scene
        if num_threads is not None:
            set_option(scene, "num_threads", num_threads, "Planner")
            if scene.num_threads < 0:
                raise ValueError(f"num_threads is {num_threads}, pass 0 (all cores) or a "
                                 "positive count")
        if segmentation is not None:
            set_option(scene, "segmentation", segmentation, "Planner")
        opts.scene = scene
        if isinstance(robot, str):
            robot = _sqgrasp.Robot.load(robot)
        if isinstance(reach, str):
            reach = _sqgrasp.ReachabilityMap.load(reach)
        self._planner = _sqgrasp._Planner(opts, robot, robot_base, reach)

    @property
    def options(self):
        """The PlannerOptions in use (a copy)."""
        return self._planner.options

    def plan(self, cloud, sensor_origin=None, camera_pose=None):
        """Plans grasps on a cloud in the camera frame.

        cloud: a PointCloud, an (N, 3) float64 array (read without copying when
        C-contiguous) or an organised (H, W, 3) array, metres. sensor_origin: (3,)
        overrides the cloud's (default: the PointCloud's, or zero). camera_pose:
        the camera's 4 x 4 pose X_WC in a world frame; the result is then in that
        frame (as `sqgrasp plan --camera-pose`). Returns a PlanResult.
        """
        return self._planner.plan(cloud, sensor_origin, camera_pose)

    def __repr__(self):
        o = self.options
        return f"Planner(gripper={o.gripper.name!r}, top_per_object={o.top_per_object})"


def fit_scene(cloud, options=None, sensor_origin=None, **kwargs):
    """Segments a scene and fits a superquadric to every object (`sqgrasp fit SCENE`).

    options: a SceneOptions; keyword arguments set its fields. Returns a
    SceneResult (to_json() is the CLI's document).
    """
    opts = merge_options(_sqgrasp.SceneOptions, options, kwargs, "options")
    return _sqgrasp._fit_scene(cloud, opts, sensor_origin)
