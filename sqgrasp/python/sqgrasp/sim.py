"""The clutter-removal simulator as an environment (docs/python.md, docs/sim.md).

``ClutterRemoval`` runs sqgrasp-sim's protocol (VGN/GIGA) in process: MuJoCo
scenes of ``packed`` or ``pile`` objects, one noisy depth view per attempt,
and a parallel-jaw hand of the Franka hand's dimensions. Step it by hand::

    env = ClutterRemoval(scenario="pile", objects="primitives")
    env.reset()
    while not env.done:
        obs = env.observe()                  # obs.cloud, obs.depth, obs.intrinsics, obs.camera_pose
        X_WG = my_planner(obs)               # 4 x 4 in the world frame W
        outcome = env.execute(X_WG)          # outcome.result, .success, .reason, .object

or benchmark a planner under the protocol with ``run()``, which writes the same
RESULTS.json as ``sqgrasp-sim`` (``run("sqgrasp")`` runs the built-in planner
and equals the CLI's document in everything but the timing fields).

Frames: the world frame W has the table top at z = 0 and the 0.3 m workspace
centred on its origin; the camera frame C is the optical frame (x right,
y down, z forward); grasp poses X_WG are the gripper frame G (origin at the
TCP between the pads, +z the approach, +-y the closing direction) in W.

Seeds: a run seeded ``seed`` (``sqgrasp-sim --seed``) seeds its round r with
``round_seed(seed, r)``, whatever rounds run before it; the views of a round
follow from its seed and the attempt's index. So ``reset()`` number r + 1
after ``ClutterRemoval(seed=S)`` (or ``reset(round_index=r)``) is round r of
``sqgrasp-sim --seed S``, and ``reset(seed=S)`` is its round 0.
"""

import dataclasses
import json
import math
import os
import tempfile
import time

import numpy as np

from . import _sqgrasp

__all__ = [
    "CameraModel",
    "ClutterOptions",
    "ClutterRemoval",
    "DepthNoise",
    "HAS_SIM",
    "Observation",
    "Outcome",
    "PRE_SHAPE_MARGIN_M",
    "PhysicsOptions",
    "SimObjectSet",
    "SimPlanner",
    "builtin_planner",
    "load_sim_objects",
    "round_seed",
]

HAS_SIM = bool(getattr(_sqgrasp, "has_sim", False))

if HAS_SIM:
    from ._sqgrasp import (  # noqa: F401  (the public API)
        CameraModel,
        ClutterOptions,
        DepthNoise,
        Observation,
        PhysicsOptions,
        SimObjectSet,
        SimPlanner,
        builtin_planner,
        load_sim_objects,
        round_seed,
    )
else:  # the simulator was not built (MuJoCo, Embree, TinyXML or qhull missing)

    def _missing(*_args, **_kwargs):
        raise ImportError(
            "sqgrasp was built without the simulator (MuJoCo 2.2, Embree 3, TinyXML or qhull "
            "not found: install libmujoco-dev libembree-dev libtinyxml-dev libqhull-dev and "
            "rebuild)"
        )

    CameraModel = ClutterOptions = DepthNoise = PhysicsOptions = _missing
    builtin_planner = load_sim_objects = round_seed = _missing
    Observation = SimObjectSet = SimPlanner = None

_REASONS = {
    "success": "{object} was held after the lift and is removed",
    "collision_at_pregrasp": "the hand touched {touched} at the pre-grasp; the attempt was aborted",
    "missed": "the fingers closed on nothing (no object held after closing)",
    "slipped": "{object} was held at closing but lost during the lift",
    "unreachable": "the arm found no collision-free IK or path for the grasp; nothing moved",
    "arm_collision": "an arm link touched {touched} while moving; the attempt was stopped",
    "simulation_unstable": "MuJoCo diverged during the attempt; it is not counted and the round "
    "is over",
}


@dataclasses.dataclass(frozen=True)
class Outcome:
    """What ``ClutterRemoval.execute()`` did.

    result: the outcome's name as RESULTS.json writes it: "success",
        "collision_at_pregrasp", "missed", "slipped", or "simulation_unstable"
        (MuJoCo diverged: the attempt is not counted and the round is over).
    success: result == "success" (the object is removed).
    reason: the result in words.
    object: the object type the attempt counts for (the one held or touched,
        else the remaining one nearest the TCP); None when not counted.
    opening_m: the pad distance at the end (after the lift, after closing, or
        as opened at the pre-grasp), metres.
    approach_shortfall_m: how far short of X_WG the approach stopped, metres.
    done: the round is over after this attempt; end_reason says why
        ("cleared", "consecutive_failures", "attempt_limit",
        "simulation_unstable"), else "".
    """

    result: str
    success: bool
    reason: str
    object: object
    opening_m: float
    approach_shortfall_m: float
    done: bool
    end_reason: str


def _grasp_fields(grasp, index):
    """(X_WG, width_m or None, score) of one grasp a planner returned."""
    if isinstance(grasp, dict):
        if "X_WG" in grasp:
            pose = grasp["X_WG"]
        elif "pose" in grasp:
            pose = grasp["pose"]
        else:
            raise ValueError(
                f"planner grasp {index} is a dict without 'X_WG'; give "
                "{'X_WG': (4, 4) pose in W, 'width_m': opening (optional), 'score': (optional)}"
            )
        width = grasp.get("width_m")
        score = grasp.get("score", 0.0)
    elif isinstance(grasp, (tuple, list)) and len(grasp) in (2, 3) and np.ndim(grasp[0]) == 2:
        pose, width = grasp[0], grasp[1]
        score = grasp[2] if len(grasp) == 3 else 0.0
    else:
        pose, width, score = grasp, None, 0.0
    if width is not None:
        width = float(width)
        if not (math.isfinite(width) and width > 0.0):
            raise ValueError(
                f"planner grasp {index} has width_m {width}; give the opening in metres "
                "(> 0), or None to open the hand fully"
            )
    return np.asarray(pose, dtype=float), width, float(score)


def _as_grasps(grasps):
    """A planner's return value as [(X_WG, width_m or None, score), ...], best first."""
    if grasps is None:
        return []
    if isinstance(grasps, np.ndarray):
        if grasps.ndim == 2:
            return [_grasp_fields(grasps, 0)]
        if grasps.ndim == 3:
            return [_grasp_fields(g, i) for i, g in enumerate(grasps)]
        raise ValueError(
            f"the planner returned an array of shape {grasps.shape}; return a (4, 4) pose, "
            "an (M, 4, 4) array or a list of grasps"
        )
    if isinstance(grasps, dict):
        return [_grasp_fields(grasps, 0)]
    if isinstance(grasps, (str, bytes)):
        raise ValueError(
            f"the planner returned a {type(grasps).__name__} ({grasps[:40]!r}); return a list of "
            "grasps best first, each a (4, 4) X_WG, (X_WG, width_m[, score]) or a dict with 'X_WG'"
        )
    try:
        items = list(grasps)
    except TypeError:
        raise ValueError(
            f"the planner returned a {type(grasps).__name__}; return a list of grasps best "
            "first, each a (4, 4) X_WG, (X_WG, width_m[, score]) or a dict with 'X_WG'"
        ) from None
    return [_grasp_fields(g, i) for i, g in enumerate(items)]


_OPTION_GROUPS = ("physics", "noise", "camera")


def _clutter_options(options, kwargs):
    """ClutterOptions from an options object and flat keyword arguments.

    A key is a field of ClutterOptions, else of its physics (PhysicsOptions),
    noise (DepthNoise) or camera (CameraModel).
    """
    if options is None:
        options = ClutterOptions()
    elif not isinstance(options, ClutterOptions):
        raise TypeError(f"options must be a ClutterOptions, got {type(options).__name__}")
    else:
        options = _copy_options(options)
    for key, value in kwargs.items():
        if _is_field(options, key):
            setattr(options, key, value)
            continue
        for group in _OPTION_GROUPS:
            part = getattr(options, group)
            if _is_field(part, key):
                setattr(part, key, value)
                break
        else:
            known = sorted(
                name
                for holder in [options] + [getattr(options, g) for g in _OPTION_GROUPS]
                for name in dir(holder)
                if not name.startswith("_") and not callable(getattr(holder, name))
            )
            raise TypeError(
                f"ClutterRemoval has no option '{key}'; its options are " + ", ".join(known)
            )
    return options


def _is_field(holder, key):
    return not key.startswith("_") and hasattr(holder, key) and not callable(getattr(holder, key))


def _copy_options(options):
    copy = ClutterOptions()
    for name in dir(options):
        if not name.startswith("_") and not callable(getattr(options, name)):
            setattr(copy, name, getattr(options, name))
    return copy


class ClutterRemoval:
    """The clutter-removal benchmark as an environment (VGN/GIGA protocol).

    ClutterRemoval(scenario="packed", objects=DIR, objects_per_round=5, seed=1,
                   max_object_width_m=0.0, robot=None, robot_base=None, options=None,
                   **options)

    scenario: "packed" (upright, side by side) or "pile" (dropped into a heap).
    objects: a directory of YCB-style object folders (sqgrasp-sim --objects,
        e.g. the shared data's ycb), "primitives" (boxes, cylinders, spheres),
        or a SimObjectSet from load_sim_objects() (to share one between
        environments). RESULTS.json records the string as given.
    objects_per_round: objects placed per round (1-20).
    seed: the run seed (sqgrasp-sim --seed); see the module's doc for how
        rounds are seeded.
    max_object_width_m: leave out object types wider than this at the
        scenario's largest scale (--max-object-width; 0 keeps all).
    robot, robot_base: an arm carrying the hand (sqgrasp-sim --robot and
        --robot-base; PhysicsOptions.set_arm): ur5, ur5e, panda or a robot
        YAML, and its (4, 4) base pose in W (None: the default base). None:
        the free-floating hand.
    options: a ClutterOptions to start from; keyword arguments then set any
        field of ClutterOptions (max_attempts_per_round,
        max_consecutive_failures, camera_distance_m, camera_elevation_rad,
        views_dir, physics, camera, noise) or of its PhysicsOptions
        (sliding_friction, finger_force_n, timestep_s, solver_iterations,
        stop_approach_at_contact, max_opening_m, ...), DepthNoise
        (sigma_at_1m_m, edge_jump_m, edge_dropout, grazing_angle_rad) or
        CameraModel (intrinsics, min_depth_m, max_depth_m). The CLI's
        --friction, --finger-force, --timestep, --solver-iterations and
        --push-through are sliding_friction, finger_force_n, timestep_s,
        solver_iterations and stop_approach_at_contact=False.

    Bad input raises ValueError (bad values, an unknown scenario, a bad
    object directory) or TypeError (an unknown option). One environment is
    used from one thread at a time; its calls release the GIL while the
    physics and the renderer run.
    """

    def __init__(
        self,
        scenario="packed",
        objects=None,
        objects_per_round=5,
        seed=1,
        max_object_width_m=0.0,
        robot=None,
        robot_base=None,
        options=None,
        **kwargs,
    ):
        if not HAS_SIM:
            _missing()
        if objects is None:
            raise ValueError(
                "objects is required: a directory of YCB-style object folders (textured.obj, "
                "textured_vhacd.stl, object.urdf), or 'primitives'"
            )
        if not isinstance(scenario, str):
            raise ValueError(f"scenario must be 'packed' or 'pile', got {scenario!r}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
        options = _clutter_options(options, kwargs)
        options.scenario = scenario
        options.objects_per_round = objects_per_round
        options.seed = seed
        if robot is not None or robot_base is not None:
            physics = options.physics
            physics.set_arm(robot, robot_base)
            options.physics = physics
        options.validate()
        self._options = options
        if isinstance(objects, SimObjectSet):
            self._objects = objects
        else:
            self._objects = load_sim_objects(os.fspath(objects), scenario, max_object_width_m)
        self._session = _sqgrasp._ClutterSession(self._objects, self._options)
        self._observed_at = None
        self.last_results_json = None

    # --- the run's settings -------------------------------------------------

    @property
    def options(self):
        """A copy of the ClutterOptions in force (its seed is the run seed)."""
        return _copy_options(self._options)

    @property
    def objects(self):
        """The SimObjectSet rounds draw from (its names, and those left out)."""
        return self._objects

    @property
    def seed(self):
        """The run seed: round r is seeded round_seed(seed, r)."""
        return self._options.seed

    # --- stepping -----------------------------------------------------------

    def reset(self, seed=None, round_index=None):
        """Starts a round and returns what was placed.

        reset() starts round 0 the first time, then the round after the last
        one; reset(round_index=r) starts round r of the run; reset(seed=S)
        makes S the run seed and starts its round 0 (or round_index). Round r
        of run seed S is the round sqgrasp-sim --seed S runs as its round r:
        the same objects, poses, views and, for the same grasps, outcomes.

        Returns a dict: round (index), seed (the round's own,
        round_seed(run seed, round)), objects (types placed, after settling)
        and scales.
        """
        if seed is not None:
            seed = int(seed)
            if seed < 0:
                raise ValueError(f"seed is {seed}; use an integer >= 0")
            self._options.seed = seed
            self._session = _sqgrasp._ClutterSession(self._objects, self._options)
            if round_index is None:
                round_index = 0
        if round_index is None:
            round_index = self._session.round_index + 1 if self._session.started else 0
        round_index = int(round_index)
        if round_index < 0:
            raise ValueError(f"round_index is {round_index}; use >= 0")
        self._session.start(round_index)
        self._observed_at = None
        record = self._session.record
        return {
            "round": round_index,
            "seed": record["seed"],
            "objects": record["objects"],
            "scales": record["scales"],
        }

    def _require_running(self, what):
        if not self._session.started:
            raise ValueError(f"{what}(): no round is running; call reset() first")
        if self._session.done:
            record = self._session.record
            raise ValueError(
                f"{what}(): round {self._session.round_index} is over ({record['end']}); "
                "call reset() to start the next round"
            )

    def observe(self):
        """The view of the next attempt, an Observation.

        .cloud is an organised PointCloud in the camera frame, .depth an
        (H, W) float32 array of metres with 0 where nothing returned,
        .intrinsics a PinholeCamera (.K its matrix), .camera_pose the (4, 4)
        X_WC. The camera sits on GIGA's viewing circle at an azimuth drawn per
        attempt; observing again before execute() returns the same view.
        """
        self._require_running("observe")
        observation = self._session.observe()
        if self._observed_at is None:
            self._observed_at = time.perf_counter()
        return observation

    def execute(self, X_WG, width=None, score=0.0):
        """Executes a grasp and returns its Outcome.

        X_WG: the (4, 4) gripper pose in the world frame W (a rigid transform;
            else ValueError). width: the opening the grasp needs, metres; when
            given the hand pre-shapes to min(max_opening_m, width +
            PRE_SHAPE_MARGIN_M) before the approach, else it opens fully (the
            protocol's rule, which run() with a built-in planner keeps).
            score: recorded with the attempt.
        The hand goes to the pre-grasp 5 cm back along the approach, moves in
        to X_WG (stopping at the first contact), closes, lifts 0.1 m; the
        other objects then settle. The time since observe() is recorded as the
        planning time. Raises ValueError when no round is running.
        """
        self._require_running("execute")
        planning_ms = 0.0
        if self._observed_at is not None:
            planning_ms = 1e3 * (time.perf_counter() - self._observed_at)
        if width is not None:
            width = float(width)
        attempt = self._session.execute(X_WG, width, float(score), planning_ms)
        self._observed_at = None
        record = self._session.record
        if attempt is None:
            return Outcome(
                "simulation_unstable",
                False,
                _REASONS["simulation_unstable"],
                None,
                math.nan,
                math.nan,
                True,
                record["end"],
            )
        result = attempt["result"]
        reason = _REASONS[result].format(
            object=attempt["object"],
            touched=attempt["object"] if attempt["touched"] else "the table",
        )
        return Outcome(
            result,
            result == "success",
            reason,
            attempt["object"],
            attempt["opening_m"],
            attempt["approach_shortfall_m"],
            self._session.done,
            record["end"],
        )

    def no_grasp(self):
        """The planner found nothing on the current view: the round ends as "no_grasp"."""
        self._require_running("no_grasp")
        planning_ms = 0.0
        if self._observed_at is not None:
            planning_ms = 1e3 * (time.perf_counter() - self._observed_at)
        self._session.no_grasp(planning_ms)
        self._observed_at = None

    @property
    def done(self):
        """The round is over (or none was started): call reset()."""
        return (not self._session.started) or self._session.done

    @property
    def end_reason(self):
        """Why the round ended: "cleared", "no_grasp", "consecutive_failures",
        "attempt_limit", "simulation_unstable"; "" while it runs."""
        return self._session.record["end"] if self._session.started else ""

    @property
    def round_index(self):
        """The round running or last run (-1 before the first reset())."""
        return self._session.round_index

    @property
    def round(self):
        """The round so far: a dict with seed, objects, scales, removed, end and attempts."""
        return self._session.record

    @property
    def remaining_objects(self):
        """The names of the objects still on the table."""
        return self._session.remaining_objects

    # --- the benchmark ------------------------------------------------------

    def run(
        self,
        planner="sqgrasp",
        rounds=100,
        progress=None,
        planner_name=None,
        robot_filter=True,
        reach=None,
    ):
        """Runs rounds 0 .. rounds-1 of the protocol and returns RESULTS.json as a dict.

        planner: "sqgrasp" or "baseline" (sqgrasp-sim's built-in planners, run
            in C++ without the GIL), a SimPlanner, or a Python callable
            planner(observation) -> grasps best first, each a (4, 4) X_WG in
            the world frame W, a tuple (X_WG, width_m[, score]) or a dict
            {"X_WG": ..., "width_m": ..., "score": ...}; an (M, 4, 4) array
            also does. Only the first grasp is executed; an empty list (or
            None) ends the round as "no_grasp". A grasp with a width
            pre-shapes the hand (execute()); its width_m is recorded (else
            the hand's maximum opening).
        rounds: how many rounds (1-100000).
        progress: None or a callable progress(done, total), after each round.
        planner_name: the document's "planner" (default: the built-in's name,
            or "python").
        robot_filter, reach: with an arm, the built-in "sqgrasp" keeps the
            grasps the arm can execute ("sqgrasp+ik-filter"); robot_filter=
            False runs the robot-agnostic ranking (--no-robot-filter), and
            reach (a ReachabilityMap of the same arm) adds its index to the
            score (--reach).

        The document is the one sqgrasp-sim writes for the same options (all
        but wall_time_s and the planning times equal for the built-in
        planners); it is also kept as the text last_results_json
        (write_results()). The stepping state (reset/observe/execute) is not
        touched. Ctrl-C stops the run after the current round.
        """
        options = self._run_options(rounds)
        if isinstance(planner, str):
            planner = builtin_planner(planner, options.physics, robot_filter, reach)
        if isinstance(planner, SimPlanner):
            name = planner.name
        elif callable(planner):
            user_planner = planner

            def adapter(observation):
                return _as_grasps(user_planner(observation))

            planner = _sqgrasp._python_planner(adapter, options.physics.max_opening_m)
            name = "python"
        else:
            raise ValueError(
                f"planner must be 'sqgrasp', 'baseline' or a callable, got {planner!r}"
            )
        if planner_name is not None:
            name = str(planner_name)
        if progress is not None and not callable(progress):
            raise ValueError("progress must be None or a callable progress(done, total)")
        text = _sqgrasp._run_clutter_removal(self._objects, planner, options, name, progress)
        self.last_results_json = text
        return json.loads(text)

    def _run_options(self, rounds):
        if isinstance(rounds, bool) or not isinstance(rounds, (int, np.integer)):
            raise ValueError(f"rounds must be an integer 1-100000, got {rounds!r}")
        options = _copy_options(self._options)
        options.rounds = int(rounds)
        options.validate()
        return options

    def write_results(self, path):
        """Writes the last run()'s RESULTS.json (the bytes sqgrasp-sim -o writes)."""
        if self.last_results_json is None:
            raise ValueError("write_results(): nothing to write; call run() first")
        # Atomically, as the CLI writes it: a temporary file beside the target,
        # then a rename, so a failure leaves no half-written file.
        path = os.fspath(path)
        directory = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(directory):
            raise ValueError(f"write_results(): the directory of '{path}' does not exist; "
                             "create it or pass another path")
        temporary = None
        try:
            with tempfile.NamedTemporaryFile("w", encoding="utf-8", dir=directory,
                                             prefix=".results-", delete=False) as out:
                temporary = out.name
                out.write(self.last_results_json)
            os.replace(temporary, path)
            temporary = None
        except OSError as error:
            raise ValueError(f"write_results(): cannot write '{path}' ({error.strerror}); "
                             "check the path and its permissions") from error
        finally:
            if temporary is not None and os.path.exists(temporary):
                os.remove(temporary)

    def __repr__(self):
        return (
            f"ClutterRemoval(scenario={self._options.scenario!r}, objects={self._objects.dir!r}, "
            f"objects_per_round={self._options.objects_per_round}, seed={self._options.seed})"
        )


PRE_SHAPE_MARGIN_M = getattr(_sqgrasp, "PRE_SHAPE_MARGIN_M", 0.01)
