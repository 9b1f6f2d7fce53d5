"""GripperSpec, the presets, gripper YAML and the gripper's bodies from Python."""

import math

import numpy as np
import pytest

import sqgrasp

YAML = """\
name: test-hand
max_opening_m: 0.1
min_opening_m: 0.01
finger_depth_m: 0.045
finger_width_m: 0.025
finger_thickness_m: 0.012
palm_size_m: [0.07, 0.2, 0.05]
tcp_from_fingertip_m: 0.008
tcp_offset:
  xyz_m: [0, 0, 0.12]
  rpy_rad: [0, 0, 1.5707963267948966]
"""


def test_presets():
    names = sqgrasp.gripper_preset_names()
    assert names == ["franka", "robotiq-2f85", "pr2"]
    for name in names:
        g = sqgrasp.gripper_preset(name)
        assert g.name == name
        g.validate()
        assert g.min_opening_m < g.max_opening_m
    franka = sqgrasp.gripper_preset("franka")
    assert franka.max_opening_m == 0.08 and franka.finger_depth_m == 0.05
    assert franka.finger_thickness_m == 0.012 and franka.tcp_from_fingertip_m == 0.01
    np.testing.assert_allclose(franka.palm_size_m, [0.063, 0.204, 0.063])
    X = franka.X_FG
    np.testing.assert_allclose(X[:3, 3], [0, 0, 0.1034])
    c, s = math.cos(-math.pi / 4), math.sin(-math.pi / 4)
    np.testing.assert_allclose(X[:3, :3], [[c, -s, 0], [s, c, 0], [0, 0, 1]], atol=1e-15)
    assert repr(franka).startswith("GripperSpec(name='franka', max_opening_m=0.08")


def test_unknown_preset_lists_the_known_ones():
    with pytest.raises(ValueError, match="unknown gripper 'ur5'; the built-in ones are franka, "
                                         "robotiq-2f85, pr2"):
        sqgrasp.gripper_preset("ur5")


def test_load_gripper_by_name_and_path(tmp_path):
    assert sqgrasp.load_gripper("pr2").max_opening_m == 0.09
    path = tmp_path / "hand.yaml"
    path.write_text(YAML)
    g = sqgrasp.load_gripper(str(path))
    assert g.name == "test-hand" and g.max_opening_m == 0.1 and g.min_opening_m == 0.01
    with pytest.raises(ValueError, match=r"gripper 'nope' is neither a built-in gripper "
                                         r"\(franka, robotiq-2f85, pr2\) nor a readable YAML"):
        sqgrasp.load_gripper("nope")
    bad = tmp_path / "bad.yaml"
    bad.write_text(YAML.replace("max_opening_m: 0.1", "max_opening_m: wide"))
    with pytest.raises(ValueError, match="bad.yaml: 'max_opening_m' is 'wide', not a number"):
        sqgrasp.load_gripper(str(bad))


def test_parse_gripper_yaml():
    g = sqgrasp.parse_gripper_yaml(YAML)
    assert g.name == "test-hand"
    assert (g.finger_depth_m, g.finger_width_m, g.finger_thickness_m) == (0.045, 0.025, 0.012)
    np.testing.assert_allclose(g.palm_size_m, [0.07, 0.2, 0.05])
    assert g.tcp_from_fingertip_m == 0.008
    np.testing.assert_allclose(g.X_FG, [[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0.12],
                                        [0, 0, 0, 1]], atol=1e-15)
    # Without a name the source names it.
    unnamed = sqgrasp.parse_gripper_yaml(YAML.replace("name: test-hand\n", ""), "mine.yaml")
    assert unnamed.name == "mine.yaml"


@pytest.mark.parametrize("text, message", [
    ("max_opening_m: [", "gripper <string>: not valid YAML"),
    ("- 1\n- 2\n", "expected a map of keys"),
    (YAML + "colour: red\n", "unknown key 'colour'; the keys are name, max_opening_m"),
    (YAML.replace("finger_width_m: 0.025\n", ""), "missing key 'finger_width_m'"),
    (YAML.replace("[0.07, 0.2, 0.05]", "[0.07, 0.2]"), "'palm_size_m' must be a list of 3"),
    (YAML.replace("min_opening_m: 0.01", "min_opening_m: 0.2"),
     "min_opening_m 0.2 is not below max_opening_m 0.1"),
    (YAML.replace("xyz_m", "xyz"), "unknown key 'tcp_offset.xyz'"),
])
def test_parse_gripper_yaml_errors(text, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("(", r"\(")):
        sqgrasp.parse_gripper_yaml(text)


def test_spec_kwargs_and_validation():
    g = sqgrasp.GripperSpec(name="mine", max_opening_m=0.05, palm_size_m=(0.05, 0.1, 0.04))
    assert g.name == "mine" and g.max_opening_m == 0.05
    np.testing.assert_allclose(g.palm_size_m, [0.05, 0.1, 0.04])
    np.testing.assert_array_equal(g.X_FG, np.eye(4))
    g.validate()
    X = np.eye(4)
    X[2, 3] = 0.1
    g.X_FG = X
    assert g.X_FG[2, 3] == 0.1
    with pytest.raises(TypeError, match="GripperSpec has no option 'opening_m'"):
        sqgrasp.GripperSpec(opening_m=0.05)
    with pytest.raises(ValueError, match="X_FG is not a rigid transform"):
        g.X_FG = 2 * np.eye(4)
    with pytest.raises(ValueError, match="palm_size_m must be three numbers"):
        g.palm_size_m = (0.1, 0.2)
    bad = sqgrasp.GripperSpec(name="bad", finger_depth_m=-0.01)
    with pytest.raises(ValueError, match="GripperSpec 'bad'.*finger_depth_m"):
        bad.validate()
    bad = sqgrasp.GripperSpec(name="bad", tcp_from_fingertip_m=0.06)
    with pytest.raises(ValueError, match="the TCP must lie between the fingertips and the palm"):
        bad.validate()


def test_gripper_bodies_follow_the_layout():
    g = sqgrasp.gripper_preset("franka")
    centers, half = sqgrasp.gripper_bodies(g, 0.04)
    assert centers.shape == (3, 3) and half.shape == (3, 3)
    tip, root = 0.01, 0.01 - 0.05
    # Fingers: pads at y = +-0.02, tips at z = tcp_from_fingertip_m, roots finger_depth_m back.
    np.testing.assert_allclose(centers[0], [0, 0.02 + 0.006, (tip + root) / 2])
    np.testing.assert_allclose(centers[1], [0, -0.02 - 0.006, (tip + root) / 2])
    np.testing.assert_allclose(half[0], [0.01, 0.006, 0.025])
    np.testing.assert_allclose(half[1], half[0])
    # Palm behind the finger roots.
    np.testing.assert_allclose(half[2], [0.0315, 0.102, 0.0315])
    assert centers[2, 2] + half[2, 2] == pytest.approx(root)
    # Sweeping stretches every body back along -z, keeping its front.
    swept_c, swept_h = sqgrasp.gripper_bodies(g, 0.04, sweep_back_m=0.1)
    np.testing.assert_allclose(swept_c[:, 2] + swept_h[:, 2], centers[:, 2] + half[:, 2])
    np.testing.assert_allclose(swept_h[:, 2], half[:, 2] + 0.05)


def test_gripper_bodies_bad_input():
    g = sqgrasp.gripper_preset("franka")
    with pytest.raises(ValueError, match="opening_m 0.09 must be between 0 and the gripper's "
                                         "max_opening_m 0.08"):
        sqgrasp.gripper_bodies(g, 0.09)
    with pytest.raises(ValueError, match="opening_m"):
        sqgrasp.gripper_bodies(g, float("nan"))
    with pytest.raises(ValueError, match="sweep_back_m -1 must be finite and >= 0"):
        sqgrasp.gripper_bodies(g, 0.04, sweep_back_m=-1)
    with pytest.raises(ValueError, match="finger_width_m"):
        sqgrasp.gripper_bodies(sqgrasp.GripperSpec(finger_width_m=0), 0.04)
    with pytest.raises(TypeError):
        sqgrasp.gripper_bodies("franka", 0.04)
