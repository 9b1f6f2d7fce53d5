"""fit_superquadric() and FitOptions from Python, against known shapes and the
CLI's `sqgrasp fit --object-only`."""

import json
import math
import subprocess

import numpy as np
import pytest

import sqgrasp


def rotation_z(angle_rad):
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def quaternion_wxyz_to_matrix(q):
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


@pytest.fixture(scope="module")
def truth():
    X = np.eye(4)
    X[:3, :3] = rotation_z(0.4)
    X[:3, 3] = [0.02, -0.01, 0.6]
    return sqgrasp.Superquadric([0.045, 0.03, 0.07], 0.5, 0.8, X)


def test_options_defaults_and_kwargs():
    o = sqgrasp.FitOptions()
    assert (o.mode, o.mirror, o.residual) == ("full", "estimated", "radial")
    assert o.table is None
    np.testing.assert_array_equal(o.sensor_origin, [0, 0, 0])
    assert o.min_exponent == 0.1 and o.max_exponent == 1.9
    assert o.subsample_size == 200 and o.max_iterations == 30 and o.seed == 1
    assert o.axis_restarts is True and o.loss_scale_m == 0.004
    o = sqgrasp.FitOptions(mode="shape", mirror="bbox", residual="solina",
                           table=sqgrasp.Plane([0, 0, 2], -1), sensor_origin=(0, 0.1, 0),
                           max_iterations=7)
    assert (o.mode, o.mirror, o.residual, o.max_iterations) == ("shape", "bbox", "solina", 7)
    np.testing.assert_allclose(o.table.normal, [0, 0, 1])
    assert o.table.offset_m == pytest.approx(-0.5)
    np.testing.assert_allclose(o.sensor_origin, [0, 0.1, 0])
    o.table = None
    assert o.table is None
    o.validate()
    assert "mirror='bbox'" in repr(o)


def test_options_refuse_bad_names_and_values():
    with pytest.raises(ValueError, match="mirror must be one of 'none', 'bbox', 'estimated'"):
        sqgrasp.FitOptions(mirror="bounding_box")
    with pytest.raises(ValueError, match="mode must be one of 'full', 'shape'"):
        sqgrasp.FitOptions(mode="fast")
    with pytest.raises(ValueError, match="residual must be one of 'radial', 'solina'"):
        sqgrasp.FitOptions(residual="l2")
    with pytest.raises(TypeError, match="FitOptions has no option 'mirrror'"):
        sqgrasp.FitOptions(mirrror="none")
    with pytest.raises(TypeError, match="Plane or None"):
        sqgrasp.FitOptions(table=(0, 0, 1, 0))
    with pytest.raises(ValueError, match="sensor_origin must be finite"):
        sqgrasp.FitOptions(sensor_origin=(0, np.nan, 0))
    with pytest.raises(ValueError, match="FitOptions: max_iterations is 0; it must be >= 1"):
        sqgrasp.FitOptions(max_iterations=0).validate()
    with pytest.raises(ValueError, match="loss_scale_m is nan"):
        sqgrasp.FitOptions(loss_scale_m=float("nan")).validate()


def test_fit_recovers_a_complete_superquadric(truth):
    points = truth.sample_surface(0.003)
    result = sqgrasp.fit_superquadric(points, mirror="none")
    assert result.ok, result.summary.message
    assert result.summary.termination in ("converged", "max_iterations")
    assert result.summary.num_points == len(points)
    assert result.summary.rms_radial_m < 5e-4
    fitted = result.superquadric
    assert isinstance(fitted, sqgrasp.Superquadric)
    np.testing.assert_allclose(fitted.center, truth.center, atol=1e-3)
    np.testing.assert_allclose(np.sort(fitted.semi_axes_m), np.sort(truth.semi_axes_m),
                               rtol=0.03)
    assert fitted.volume_m3 == pytest.approx(truth.volume_m3, rel=0.03)
    # Both surfaces agree: the truth's samples lie on the fit and vice versa.
    assert np.abs(fitted.signed_radial_distance(points)).max() < 2e-3
    assert np.abs(truth.signed_radial_distance(fitted.sample_surface(0.005))).max() < 2e-3
    assert "FitResult(ok=True" in repr(result)


def test_fit_of_a_single_view_on_a_table():
    # An upright box-like object on the table z = 0, seen from a camera above
    # and to the side; only the points facing the camera are passed.
    X = np.eye(4)
    X[:3, 3] = [0.0, 0.0, 0.05]
    truth = sqgrasp.Superquadric([0.04, 0.03, 0.05], 0.3, 0.3, X)
    camera = np.array([0.0, -0.5, 0.4])
    points = truth.sample_surface(0.003)
    visible = np.einsum("ij,ij->i", truth.normals(points), camera - points) > 0
    result = sqgrasp.fit_superquadric(points[visible], table=sqgrasp.Plane([0, 0, 1], 0.0),
                                      sensor_origin=camera)
    assert result.ok, result.summary.message
    fitted = result.superquadric
    bottom = fitted.support(np.array([[0.0, 0.0, -1.0]]))[0]
    assert bottom == pytest.approx(0.0, abs=0.01)  # resting on the table
    np.testing.assert_allclose(fitted.center, truth.center, atol=0.01)


def test_fit_accepts_a_point_cloud_and_skips_non_finite_rows(truth):
    points = truth.sample_surface(n_eta=12, n_omega=16)
    with_nan = np.vstack([points, [[np.nan, 0, 0]], [[0, np.inf, 0]]])
    a = sqgrasp.fit_superquadric(with_nan, mirror="none")
    b = sqgrasp.fit_superquadric(sqgrasp.PointCloud.from_points(points), mirror="none")
    assert a.ok and b.ok
    # The two non-finite rows are skipped before the density filter counts.
    assert a.summary.num_points + a.summary.num_outliers_removed == len(points)
    assert a.summary.num_points == b.summary.num_points
    np.testing.assert_allclose(a.superquadric.pose, b.superquadric.pose)
    np.testing.assert_allclose(a.superquadric.semi_axes_m, b.superquadric.semi_axes_m)


def test_options_object_and_kwargs_merge(truth):
    points = truth.sample_surface(n_eta=12, n_omega=16)
    options = sqgrasp.FitOptions(mirror="none", max_iterations=2, axis_restarts=False)
    merged = sqgrasp.fit_superquadric(points, options, max_refine_iterations=0)
    plain = sqgrasp.fit_superquadric(points, sqgrasp.FitOptions(
        mirror="none", max_iterations=2, axis_restarts=False, max_refine_iterations=0))
    assert merged.summary.iterations == plain.summary.iterations
    np.testing.assert_array_equal(merged.superquadric.semi_axes_m, plain.superquadric.semi_axes_m)
    assert options.max_refine_iterations == 5  # the caller's options are not changed
    with pytest.raises(TypeError, match="FitOptions"):
        sqgrasp.fit_superquadric(points, options="none")


def test_bad_input_raises_the_library_message():
    rng = np.random.default_rng(3)
    with pytest.raises(ValueError, match="cloud has 9 finite points; at least 10 are needed"):
        sqgrasp.fit_superquadric(rng.uniform(size=(9, 3)))
    line = np.outer(np.linspace(0, 0.1, 50), [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="collinear"):
        sqgrasp.fit_superquadric(line)
    with pytest.raises(ValueError, match="FitSuperquadric\\(\\): FitOptions: min_exponent is nan"):
        sqgrasp.fit_superquadric(rng.uniform(size=(50, 3)), min_exponent=float("nan"))
    with pytest.raises(ValueError, match="function_tolerance"):
        sqgrasp.fit_superquadric(rng.uniform(size=(50, 3)), function_tolerance=0.0)
    with pytest.raises(ValueError, match=r"points must be an \(N, 3\) array"):
        sqgrasp.fit_superquadric(rng.uniform(size=(50, 2)))
    below = rng.uniform(size=(50, 3)) - [0, 0, 2]
    with pytest.raises(ValueError, match="above the table plane"):
        sqgrasp.fit_superquadric(below, table=sqgrasp.Plane([0, 0, 1], 0.0))


def test_matches_the_cli_fit_object_only(shared_data, bin_dir, tmp_path):
    milk = shared_data / "scans" / "milk.pcd"
    out = tmp_path / "fit.json"
    subprocess.run([str(bin_dir / "sqgrasp"), "fit", str(milk), "--object-only", "-o", str(out)],
                   check=True, capture_output=True, timeout=300)
    cli = json.loads(out.read_text())["objects"][0]
    cloud = sqgrasp.read_point_cloud(str(milk))
    result = sqgrasp.fit_superquadric(cloud, sensor_origin=cloud.sensor_origin)
    assert result.ok and cli["superquadric"] is not None
    sq = result.superquadric
    assert cli["num_points"] == len(cloud)
    assert cli["fit"]["termination"] == result.summary.termination
    assert cli["fit"]["iterations"] == result.summary.iterations
    assert cli["fit"]["rms_radial_m"] == pytest.approx(result.summary.rms_radial_m, rel=1e-9)
    np.testing.assert_allclose(cli["superquadric"]["semi_axes_m"], sq.semi_axes_m, rtol=1e-9)
    np.testing.assert_allclose(cli["superquadric"]["exponents"], [sq.e1, sq.e2], rtol=1e-9)
    np.testing.assert_allclose(cli["superquadric"]["position_m"], sq.center, atol=1e-12)
    np.testing.assert_allclose(
        quaternion_wxyz_to_matrix(cli["superquadric"]["orientation_wxyz"]), sq.pose[:3, :3],
        atol=1e-9)
    # A model of the carton's visible side: within a centimetre of its points.
    assert result.summary.rms_radial_m < 0.01
    assert np.median(sq.radial_distance(cloud.points)) < 0.01
