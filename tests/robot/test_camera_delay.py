import numpy as np
import pytest

from cerebellum_lab.robot import DelayLine, PinholeCamera


def make_camera(noise=0.0, q=0.0, seed=0):
    return PinholeCamera(1280, 1024, 1300.0, 0.9, [0.266, 0.293], 0.19425, noise, q, np.random.default_rng(seed))


def test_projection_and_calibration_round_trip():
    cam = make_camera()
    for xy in ([0.266, 0.293], [0.1, 0.0], [0.45, 0.6]):
        uv = cam.project(np.array(xy))
        assert cam.in_view(uv)
        assert np.allclose(cam.to_plane(uv), xy, atol=1e-12)
    assert np.allclose(cam.project(np.array([0.266, 0.293])), [640, 512])
    # the image's right is the robot's -x, image down is -z (camera on the +y side facing the robot)
    d = cam.project(np.array([0.276, 0.303])) - cam.project(np.array([0.266, 0.293]))
    assert d[0] < 0 and d[1] < 0
    assert cam.metres_per_pixel == pytest.approx(0.9 / 1300)


def test_quantisation_and_noise_bounds_and_seeding():
    xy = np.array([0.3, 0.2])
    cam = make_camera(q=1.0)
    err = np.abs(cam.to_plane(cam.measure(xy)) - xy)
    assert np.all(err <= 0.5 * cam.metres_per_pixel + 1e-12)
    a = [make_camera(0.2, 0.1, seed=4).measure(xy) for _ in range(1)]
    b = [make_camera(0.2, 0.1, seed=4).measure(xy) for _ in range(1)]
    assert np.array_equal(a, b)
    cam = make_camera(0.2, 0.0, seed=5)
    samples = np.array([cam.measure(xy) for _ in range(4000)]) - cam.project(xy)
    assert np.std(samples) == pytest.approx(0.2, rel=0.05)


def test_delay_line():
    line = DelayLine(3, np.array([0.0]))
    out = [line.push(np.array([float(k)]))[0] for k in range(1, 7)]
    assert out == [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]
    assert DelayLine(0, np.zeros(1)).push(np.array([7.0]))[0] == 7.0
    with pytest.raises(ValueError):
        DelayLine(-1, np.zeros(1))
