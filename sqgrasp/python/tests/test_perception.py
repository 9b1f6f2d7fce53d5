"""Readers, clouds from arrays and depth, and segmentation from Python."""

import numpy as np
import pytest

import sqgrasp


@pytest.fixture(scope="module")
def learn0(shared_data):
    return sqgrasp.read_point_cloud(str(shared_data / "mosd" / "learn" / "learn0.pcd"))


def test_read_point_cloud_is_organised_with_colour(learn0):
    assert learn0.organised
    assert (learn0.width, learn0.height) == (640, 480)
    points = learn0.points
    assert points.shape == (len(learn0), 3) and points.dtype == np.float64
    assert np.isfinite(points).all()
    assert not points.flags.writeable
    assert learn0.colors.shape == (len(learn0), 3)
    assert learn0.source_indices.max() < 640 * 480
    assert learn0.labels is not None and learn0.labels.shape == (len(learn0),)


def test_points_view_outlives_the_cloud(shared_data):
    points = sqgrasp.read_point_cloud(str(shared_data / "mosd" / "learn" / "learn1.pcd")).points
    assert np.isfinite(points).all() and points.shape[1] == 3


def test_missing_file_raises_value_error_naming_it(tmp_path):
    missing = tmp_path / "nope.pcd"
    with pytest.raises(ValueError, match="nope.pcd"):
        sqgrasp.read_point_cloud(str(missing))


def test_from_points_organised_drops_non_finite_pixels():
    grid = np.zeros((4, 5, 3))
    grid[..., 2] = 1.0
    grid[1, 2] = np.nan
    cloud = sqgrasp.PointCloud.from_points(grid)
    assert cloud.organised and (cloud.width, cloud.height) == (5, 4)
    assert len(cloud) == 19
    assert 1 * 5 + 2 not in set(cloud.source_indices.tolist())


def test_from_points_rejects_bad_shapes_and_non_finite_rows():
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        sqgrasp.PointCloud.from_points(np.zeros((10, 2)))
    bad = np.zeros((10, 3))
    bad[3, 1] = np.inf
    with pytest.raises(ValueError, match="row 3"):
        sqgrasp.PointCloud.from_points(bad)
    with pytest.raises(ValueError, match="colors"):
        sqgrasp.PointCloud.from_points(np.zeros((10, 3)), colors=np.zeros((9, 3), np.uint8))
    for colors in ("abc", [{}], np.array([["a", "b", "c"]])):
        with pytest.raises(ValueError, match="colors"):
            sqgrasp.PointCloud.from_points(np.zeros((1, 3)), colors=colors)


def test_from_depth_matches_the_pinhole_model():
    K = np.array([[500.0, 0, 2.0], [0, 400.0, 1.0], [0, 0, 1]])
    depth = np.zeros((3, 4), np.uint16)
    depth[2, 3] = 1500
    cloud = sqgrasp.PointCloud.from_depth(depth, K, depth_scale=0.001)
    assert len(cloud) == 1 and cloud.source_indices[0] == 2 * 4 + 3
    np.testing.assert_allclose(cloud.points[0], [(3 - 2.0) * 1.5 / 500, (2 - 1.0) * 1.5 / 400, 1.5])
    with pytest.raises(ValueError, match="every pixel"):
        sqgrasp.PointCloud.from_depth(np.zeros((3, 4)), K)
    with pytest.raises(ValueError, match="depth_scale"):
        sqgrasp.PointCloud.from_depth(depth, K, depth_scale=-1.0)
    with pytest.raises(ValueError, match="K must be"):
        sqgrasp.PointCloud.from_depth(depth, np.eye(4))
    with pytest.raises(ValueError, match="no skew"):
        sqgrasp.PointCloud.from_depth(depth, K + [[0, 1.0, 0], [0, 0, 0], [0, 0, 0]])
    with pytest.raises(ValueError, match="depth must be"):
        sqgrasp.PointCloud.from_depth(np.array([["a", "b"], ["c", "d"]]), K)
    with pytest.raises(ValueError, match="depth must be"):
        sqgrasp.PointCloud.from_depth(np.zeros(5), K)


def test_read_depth_image_matches_from_depth(tmp_path):
    open3d = pytest.importorskip("open3d")
    depth = np.zeros((6, 8), np.uint16)
    depth[2:5, 3:7] = 900
    depth[4, 1] = 1200
    png = tmp_path / "depth.png"
    assert open3d.io.write_image(str(png), open3d.geometry.Image(depth))
    yaml = tmp_path / "camera.yaml"
    yaml.write_text("width: 8\nheight: 6\nfx: 500\nfy: 510\ncx: 3.5\ncy: 2.5\n"
                    "depth_scale: 0.001\n")
    intrinsics = sqgrasp.read_depth_intrinsics(str(yaml))
    assert (intrinsics.camera.width, intrinsics.camera.height) == (8, 6)
    assert intrinsics.depth_scale == 0.001
    np.testing.assert_allclose(intrinsics.camera.K, [[500, 0, 3.5], [0, 510, 2.5], [0, 0, 1]])
    read = sqgrasp.read_depth_image(str(png), str(yaml))
    same = sqgrasp.PointCloud.from_depth(depth, intrinsics.camera.K, depth_scale=0.001)
    assert read.organised and (read.width, read.height) == (8, 6) and len(read) == 13
    np.testing.assert_array_equal(read.source_indices, same.source_indices)
    np.testing.assert_allclose(read.points, same.points, rtol=0, atol=1e-15)
    assert len(sqgrasp.read_point_cloud(str(png), str(yaml))) == 13
    bad = tmp_path / "bad.yaml"
    bad.write_text("width: 8\nheight: 6\nfx: -1\nfy: 510\ncx: 3.5\ncy: 2.5\ndepth_scale: 1\n")
    with pytest.raises(ValueError, match="fx"):
        sqgrasp.read_depth_intrinsics(str(bad))
    with pytest.raises(ValueError, match="intrinsics"):
        sqgrasp.read_point_cloud(str(png))
    with pytest.raises(ValueError, match="bad.yaml|fx"):
        sqgrasp.read_depth_image(str(png), str(bad))


def test_segment_matches_array_and_cloud_input(learn0):
    from_cloud = sqgrasp.segment(learn0)
    assert from_cloud.ok and len(from_cloud.objects) >= 2
    assert from_cloud.labels.shape == (len(learn0),)
    assert set(np.unique(from_cloud.labels)) >= {sqgrasp.TABLE_LABEL, sqgrasp.FIRST_OBJECT_LABEL}
    # The same points as a bare array, read without a copy, give the labels of
    # the same points as an unorganised cloud.
    points = np.ascontiguousarray(learn0.points)
    from_array = sqgrasp.segment(points, sensor_origin=learn0.sensor_origin)
    unorganised = sqgrasp.PointCloud.from_points(points, sensor_origin=learn0.sensor_origin)
    np.testing.assert_array_equal(from_array.labels, sqgrasp.segment(unorganised).labels)
    assert len(from_array.objects) >= 1
    grid = sqgrasp.labels_per_source_point(from_cloud.labels, learn0)
    assert grid.shape == (480, 640)
    np.testing.assert_array_equal(grid.ravel()[learn0.source_indices], from_cloud.labels)


def test_segment_of_an_organised_array_spreads_back_on_its_grid(learn0):
    grid = np.full((480 * 640, 3), np.nan)
    grid[learn0.source_indices] = learn0.points
    grid = grid.reshape(480, 640, 3)
    seg = sqgrasp.segment(grid, sensor_origin=learn0.sensor_origin)
    labels = sqgrasp.labels_per_source_point(seg.labels, grid)
    assert labels.shape == (480, 640)
    np.testing.assert_array_equal(labels.ravel()[learn0.source_indices], seg.labels)
    assert (labels.ravel()[np.setdiff1d(np.arange(480 * 640), learn0.source_indices)] == 0).all()
    with pytest.raises(ValueError, match="finite pixels"):
        sqgrasp.labels_per_source_point(seg.labels[:-1], grid)
    with pytest.raises(ValueError, match="labels"):
        sqgrasp.labels_per_source_point(np.zeros(3, np.uint32), learn0)
    with pytest.raises(ValueError, match="cloud must be"):
        sqgrasp.labels_per_source_point(seg.labels, np.zeros(5))


def test_segment_options_keywords_and_validation(learn0):
    euclidean = sqgrasp.segment(learn0, mode="euclidean")
    assert euclidean.ok
    with pytest.raises(TypeError, match="no option 'voxel_size'"):
        sqgrasp.segment(learn0, voxel_size=0.01)
    with pytest.raises(ValueError, match="voxel_size_m"):
        sqgrasp.segment(learn0, voxel_size_m=-1.0)
    with pytest.raises(ValueError):
        sqgrasp.SegmentationOptions(mode="bogus")
    with pytest.raises(ValueError, match="seed is -1"):
        sqgrasp.segment(learn0, seed=-1)
    with pytest.raises(ValueError, match="crop_box is 5"):
        sqgrasp.SegmentationOptions(crop_box=5)
    with pytest.raises(ValueError, match="min_m"):
        sqgrasp.CropBox([0, 0], [1, 1, 1])
    options = sqgrasp.SegmentationOptions(mode="euclidean")
    sqgrasp.segment(learn0, options, voxel_size_m=0.004)
    assert options.mode == "euclidean" and options.voxel_size_m == 0.005  # unchanged


def test_segment_table_planarity_and_depth_discontinuities(shared_data):
    # A 360-degree scan of a can has no table: the strip a plane slab cuts
    # from its side is curved, and the planarity test refuses it.
    krylon = sqgrasp.read_point_cloud(str(shared_data / "scans" / "krylon.pcd"))
    seg = sqgrasp.segment(krylon)
    assert not seg.ok and "not flat" in seg.message and len(seg.objects) == 0
    assert sqgrasp.segment(krylon, table_max_median_tilt_deg=90.0).ok
    with pytest.raises(ValueError, match="table_max_median_tilt_deg"):
        sqgrasp.segment(krylon, table_max_median_tilt_deg=0.0)
    # The depth-discontinuity cue is an option (off by default) that acts on
    # organised clouds only: on learn2 it changes the labels of the organised
    # cloud (a few hundred points) but not of the same points unorganised.
    learn2 = sqgrasp.read_point_cloud(str(shared_data / "mosd" / "learn" / "learn2.pcd"))
    assert not sqgrasp.SegmentationOptions().depth_discontinuities
    on = sqgrasp.segment(learn2, depth_discontinuities=True)
    off = sqgrasp.segment(learn2)
    assert on.ok and off.ok
    assert not np.array_equal(np.asarray(on.labels), np.asarray(off.labels))
    points = np.asarray(learn2.points)
    unorganised_on = sqgrasp.segment(points, depth_discontinuities=True)
    unorganised_off = sqgrasp.segment(points)
    assert np.array_equal(np.asarray(unorganised_on.labels), np.asarray(unorganised_off.labels))
    with pytest.raises(ValueError, match="depth_jump_sigmas"):
        sqgrasp.segment(learn2, depth_jump_sigmas=-1.0)


def test_options_refuse_read_only_fields_as_unknown():
    with pytest.raises(TypeError, match="no option 'poses_per_sphere'") as error:
        sqgrasp.ReachMapOptions(poses_per_sphere=10)
    assert "resolution_m" in str(error.value) and "poses_per_sphere," not in str(error.value)
