"""The stereo rig (``robot/camera=stereo``, issue 27): triangulation against the ground truth, against OpenCV's
``triangulatePoints`` and against the rectified pair's closed form Z = f·B/d; its depth error against the
first-order formula Z²/(f·B)·√2·σ (Hartley & Zisserman); and the loop with it."""

from __future__ import annotations

import json
import shutil
import subprocess

import cv2
import numpy as np
import pytest

from cerebellum_lab.robot.camera import PinholeCamera
from cerebellum_lab.robot.cameras import camera_fingerprint, make_camera
from cerebellum_lab.robot.stereo_camera import StereoCamera

PLANE_Y = 0.19425  # the UR3's marker plane (configs/robot/ur3.yaml)


def rig(noise_px=0.0, quantization_px=0.0, baseline=0.12, distance=0.9, seed=0):
    return StereoCamera(1280, 1024, 1300.0, distance, [0.266, 0.293], PLANE_Y, baseline, noise_px, quantization_px,
                        np.random.default_rng(seed))


def _points(n, seed=1):
    """World points in front of the rig: across the arm's workspace, and off the marker plane by ±0.3 m."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0.05, 0.45, n), PLANE_Y + rng.uniform(-0.3, 0.3, n), rng.uniform(0.0, 0.6, n)])


def test_without_noise_the_triangulated_point_is_the_true_one_on_and_off_the_plane():
    camera = rig()
    seen = 0
    for p in _points(200):
        uv = camera.project_world(p)
        if camera.in_view(uv):  # a point close to the rig and off-centre leaves the image
            seen += 1
            np.testing.assert_allclose(camera.to_world(uv), p, rtol=0, atol=1e-9)
    assert seen >= 150
    xy = np.array([0.3, 0.2])
    np.testing.assert_allclose(camera.to_plane(camera.project(xy)), xy, rtol=0, atol=1e-9)


def test_the_dlt_equals_opencvs_triangulate_points_with_noisy_pixels():
    camera = rig(noise_px=0.5)
    points = _points(100, seed=2)
    pixels = np.array([camera.measure_world(p) for p in points])
    left, right = camera.projections
    opencv = cv2.triangulatePoints(left, right, pixels[:, 0:2].T.copy(), pixels[:, 2:4].T.copy())
    opencv = (opencv[:3] / opencv[3]).T
    ours = np.array([camera.to_world(uv) for uv in pixels])
    np.testing.assert_allclose(ours, opencv, rtol=0, atol=1e-6)  # µm: the same linear method
    assert np.abs(ours - points).max() > 1e-4  # the noise is there: this compares two estimates, not two truths


def test_the_rig_is_rectified_its_depth_is_focal_times_baseline_over_disparity():
    camera = rig()
    for p in _points(50, seed=3):
        uv = camera.project_world(p)
        assert uv[1] == pytest.approx(uv[3], abs=1e-9)  # the same row in both views
        depth = camera.center_world[1] - p[1]  # along the optical axes (−y)
        assert camera.f * camera.baseline / (uv[0] - uv[2]) == pytest.approx(depth, rel=1e-9)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_depth_error_grows_with_the_square_of_the_depth_as_the_disparity_formula_says(seed):
    stds = {}
    for depth in (0.5, 1.0, 2.0):
        camera = rig(noise_px=0.3, distance=depth, seed=seed)
        p = np.array([0.266, PLANE_Y, 0.293])
        estimates = np.array([camera.to_world(camera.measure_world(p)) for _ in range(4000)])
        stds[depth] = float(estimates[:, 1].std())
        assert stds[depth] == pytest.approx(camera.depth_error_std(depth), rel=0.08)
    assert stds[2.0] / stds[0.5] == pytest.approx(16.0, rel=0.15)


def test_the_configs_camera_is_mono_or_stereo_and_a_mono_camera_keeps_its_fingerprint():
    mono = {"width": 1280, "height": 1024, "focal_px": 1300.0, "distance": 0.9, "view_center": [0.266, 0.293],
            "noise_px": 0.2, "quantization_px": 0.1, "delay_periods": 2}
    assert isinstance(make_camera(mono, PLANE_Y, np.random.default_rng(0)), PinholeCamera)
    stereo = {**mono, "kind": "stereo", "baseline": 0.12}
    assert isinstance(make_camera(stereo, PLANE_Y, np.random.default_rng(0)), StereoCamera)
    old = {k: v for k, v in mono.items() if k != "delay_periods"}
    assert camera_fingerprint({**mono, "kind": "mono", "baseline": None}) == old == camera_fingerprint(mono)
    assert camera_fingerprint(stereo) == {**old, "kind": "stereo", "baseline": 0.12}


def test_the_loop_reaches_its_targets_through_the_stereo_rig(tmp_path):
    folder = tmp_path / "stereo"
    done = subprocess.run([shutil.which("cerebellum-lab") or "cerebellum-lab", "robot/camera=stereo",
                           "controller=jacobian", "task=radial", "task.n_targets=4", "task.repetitions=1",
                           "figures=false", "progress=false", f"hydra.run.dir={folder}"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["success_rate"] == 1.0
    assert "kind: stereo" in (folder / "config.yaml").read_text()
    # the log holds each view's calibration and the marker's measured pixel in it, per period
    from cerebellum_lab.recording.mcap_reader import read_run

    log = read_run(folder / "log.mcap", ["/camera/left/calibration", "/camera/right/calibration",
                                         "/camera/left/marker", "/camera/right/marker", "/joint_states"])
    right = log["/camera/right/calibration"]["P"][0].reshape(3, 4)
    assert right[0, 3] == pytest.approx(-1300.0 * 0.12)  # −f·B: ROS's rectified-pair convention
    uv = {view: np.array([[c["position"]["x"], c["position"]["y"]] for c in circles[:, 0]])
          for view, circles in ((v, log[f"/camera/{v}/marker"]["circles"]) for v in ("left", "right"))}
    assert len(uv["left"]) == len(log["/joint_states"]["t"])
    disparity = uv["left"][:, 0] - uv["right"][:, 0]  # the marker is on its plane, 0.9 m from the rig
    assert disparity.mean() == pytest.approx(-right[0, 3] / 0.9, abs=0.05)
    assert np.abs(uv["left"][:, 1] - uv["right"][:, 1]).max() < 2.0  # the same row, up to the pixel noise
