"""Range checks the typed schemas cannot express; each failure is one ConfigError naming the key.

The message format is ``<key>=<value>: <what is allowed>``, printed by the CLI as a single line.  The
``check_*`` helpers are public because each task checks its own keys with them
(``closed_loop.task_registry``: a task's ranges live with the task, not here).
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Mapping
from typing import Any

import numpy as np

from cerebellum_lab.config.renamed_keys import given_as
from cerebellum_lab.control import available_controllers
from cerebellum_lab.errors import ConfigError
from cerebellum_lab.network.thread_policy import AUTO, ThreadPolicy
from cerebellum_lab.robot.cameras import CAMERAS
from cerebellum_lab.robot.models import ROBOT_MODELS, robot_model
from cerebellum_lab.robot.planar_arm import PlanarArm
from cerebellum_lab.robot.servo import SERVOS, UR_SPEEDJ_ACCELERATION
from cerebellum_lab.robot.ur3 import LOCKED_JOINTS, SPATIAL_LOCKED_JOINTS


def check_finite(cfg: Mapping[str, Any], prefix: str, k: str) -> None:
    value = cfg[k]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{prefix}.{k}", value, "must be a finite number")


def check_positive(cfg: Mapping[str, Any], prefix: str, *keys: str) -> None:
    for k in keys:
        check_finite(cfg, prefix, k)
        if not cfg[k] > 0:
            raise ConfigError(f"{prefix}.{k}", cfg[k], "must be > 0")


def _whole(value: Any) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def thread_policy(engine: Mapping[str, Any] | None) -> ThreadPolicy:
    """``engine.*`` (configs/config.yaml) as the policy every network's engine follows; ConfigError naming
    the key for a bad value. A config without ``engine`` (built by hand, not composed) runs on 1 thread.
    ``cores: null`` is every core; the apps set 1 for a job that shares the machine before this is read."""
    if engine is None:
        return ThreadPolicy()
    from cerebellum_lab.network.engine import available_threads

    most = available_threads()
    if not isinstance(engine, Mapping) or set(engine) != {"threads", "cores", "auto_min_neurons"}:
        raise ConfigError("engine", engine, "must be {threads: auto|N, cores: null|N, auto_min_neurons: N} "
                          "(configs/config.yaml)")
    threads, cores, minimum = engine["threads"], engine["cores"], engine["auto_min_neurons"]
    if threads != AUTO and not (_whole(threads) and 1 <= threads <= most):
        raise ConfigError("engine.threads", threads, f"choose auto or a number of threads from 1 to {most} "
                          "(NUMBA_NUM_THREADS; the same spikes on every count)")
    if cores is not None and not (_whole(cores) and 1 <= cores <= most):
        raise ConfigError("engine.cores", cores, f"choose null (every core) or a number from 1 to {most}")
    if not (_whole(minimum) and minimum >= 1):
        raise ConfigError("engine.auto_min_neurons", minimum, "must be an integer ≥ 1 (neurons)")
    return ThreadPolicy(threads=None if threads == AUTO else int(threads),
                        cores=most if cores is None else int(cores), auto_min_neurons=int(minimum))


#: Seeds are whole numbers below this (64-bit signed integers, as numpy and HDF5 store them).
MAX_SEED = 2**63


def validate_seed(seed: Any) -> int:
    """The run's seed as an int; ConfigError for anything but a whole number in [0, 2⁶³) (``seed=1.5`` must not
    silently run seed 1, nor ``seed=abc`` end in a traceback; a seed is stored as a 64-bit integer in the
    checkpoints, the NWB export and every tool that reads a summary, so a larger one would not come back)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError("seed", seed, "must be an integer ≥ 0")
    if seed >= MAX_SEED:
        raise ConfigError("seed", seed, f"must be below 2⁶³ ({MAX_SEED}): seeds are stored as 64-bit integers")
    return seed


def check_non_negative(cfg: Mapping[str, Any], prefix: str, *keys: str) -> None:
    for k in keys:
        check_finite(cfg, prefix, k)
        if not cfg[k] >= 0:
            raise ConfigError(f"{prefix}.{k}", cfg[k], "must be >= 0")


def _delay(value: Any, key: str) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ConfigError(key, value, "must be an integer >= 0 (control periods)")


def check_vector(value: Any, key: str, n: int) -> np.ndarray:
    """``value`` as ``n`` finite numbers, or a ConfigError naming ``key``."""
    try:
        a = np.asarray(list(value), dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(key, value, f"must be {n} finite numbers") from None
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise ConfigError(key, value, f"must be {n} finite numbers")
    return a


def check_pair(value: Any, key: str) -> np.ndarray:
    try:
        a = np.asarray(list(value), dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(key, value, "must be two finite numbers") from None
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise ConfigError(key, value, "must be two finite numbers")
    return a


#: A robot's folder under runs/: one plain name and its slash, or nothing.
_RUNS_FOLDER = re.compile(r"([A-Za-z0-9_][A-Za-z0-9_.-]*/)?")


def validate_robot(r: Mapping[str, Any]) -> None:
    """Checks of ``robot.*`` that need no model: the common part, then the kinematic model's own."""
    check_positive(r, "robot", "control_period", "speed_limit")
    check_non_negative(r, "robot", "lag_time_constant", "workspace_margin_deg")
    if not 0.001 <= float(r["control_period"]) <= 10.0:  # a period holds whole 1-ms network steps
        raise ConfigError("robot.control_period", r["control_period"], "must be in [0.001, 10] s: a control "
                          "period is at least one 1-ms network step (the paper's is 0.08)")
    folder = r.get("runs_folder", "")
    if not isinstance(folder, str) or not _RUNS_FOLDER.fullmatch(folder) or folder.startswith("."):
        raise ConfigError("robot.runs_folder", folder, "must be '' or one plain folder name ending in / (planar3/)")
    model = robot_model(r)
    if model not in ROBOT_MODELS:
        raise ConfigError("robot.model", r.get("model"), f"choose one of {', '.join(ROBOT_MODELS)}")
    {"ur3_planar": _validate_ur3, "ur3_spatial": _validate_ur3_spatial}.get(model, _validate_link_chain)(r)
    _validate_sensors(r)
    _validate_servo(r.get("servo"))


def _validate_servo(servo: Mapping[str, Any] | None) -> None:
    """``robot.servo`` (robot/servo.py); absent (a config built by hand): the ideal servo."""
    if servo is None:
        return
    kind = servo.get("kind")
    if kind not in SERVOS:
        raise ConfigError("robot.servo.kind", kind, f"choose one of {', '.join(SERVOS)} (robot/servo=speedj)")
    acceleration, latency = servo.get("acceleration"), servo.get("latency_periods", 0)
    if kind == "ideal":
        for key, value, unset in (("acceleration", acceleration, None), ("latency_periods", latency, 0)):
            if value != unset:
                raise ConfigError(f"robot.servo.{key}", value, f"only with robot/servo=speedj; the ideal servo's "
                                  f"lag is robot.lag_time_constant (leave it {'null' if unset is None else unset})")
        return
    if isinstance(acceleration, bool) or not isinstance(acceleration, (int, float)) or not (
            math.isfinite(acceleration) and 0 < acceleration <= 1000):
        raise ConfigError("robot.servo.acceleration", acceleration, "must be a finite number in (0, 1000] rad/s² "
                          f"(of the leading axis; ur_rtde's speedJ default is {UR_SPEEDJ_ACCELERATION})")
    if isinstance(latency, bool) or not isinstance(latency, int) or not 0 <= latency <= 100:
        raise ConfigError("robot.servo.latency_periods", latency, "must be an integer in 0 … 100 (control periods)")


def _validate_link_chain(r: Mapping[str, Any]) -> None:
    lengths = list(r["link_lengths"])
    if not lengths or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0
                              for x in lengths):
        raise ConfigError("robot.link_lengths", lengths, "must be one or more finite lengths > 0 (m)")
    n = len(lengths)
    names = list(r["joint_names"])
    ranges = list(r["joint_range_deg"])
    if len(names) == len(ranges) != n:  # the lengths disagree with both: the links are what changed
        raise ConfigError("robot.link_lengths", lengths, f"gives {n} links, but robot.joint_names and "
                          f"robot.joint_range_deg give {len(names)} joints; give one length per joint")
    if len(names) != n or len(set(names)) != n:
        raise ConfigError("robot.joint_names", names, f"must be {n} distinct names, one per link")
    if len(ranges) != n:
        raise ConfigError("robot.joint_range_deg", ranges, f"must be {n} [lower, upper] pairs, one per joint")
    for k, pair in enumerate(ranges):
        lo, hi = check_pair(pair, f"robot.joint_range_deg.{k}")
        if not -360.0 <= lo < hi <= 360.0:
            raise ConfigError(f"robot.joint_range_deg.{k}", pair, "must be [lower, upper] with -360 <= lower < upper "
                              "<= 360 degrees")
    check_pair(r["base"], "robot.base")


def _validate_ur3_joints(r: Mapping[str, Any], locked: tuple[str, ...], ranges: dict[str, tuple[int, int]]) -> None:
    """A reduced UR3's locked posture (exactly ``locked``) and the ranges of its free joints (within the URDF's)."""
    posture = dict(r["locked_posture_deg"])
    if sorted(posture) != sorted(locked):
        raise ConfigError("robot.locked_posture_deg", sorted(posture), f"must set exactly {list(locked)}")
    for key, (lo_min, hi_max) in ranges.items():
        lo, hi = check_pair(r[key], f"robot.{key}")
        if not (lo_min <= lo < hi <= hi_max):
            raise ConfigError(f"robot.{key}", r[key], f"must be [lower, upper] with {lo_min} <= lower < upper <= "
                              f"{hi_max} (the URDF's limits)")


def _validate_ur3(r: Mapping[str, Any]) -> None:
    _validate_ur3_joints(r, LOCKED_JOINTS, {"shoulder_range_deg": (-360, 360), "elbow_range_deg": (-180, 180)})


def _validate_ur3_spatial(r: Mapping[str, Any]) -> None:
    _validate_ur3_joints(r, SPATIAL_LOCKED_JOINTS, {"pan_range_deg": (-360, 360), "shoulder_range_deg": (-360, 360),
                                                    "elbow_range_deg": (-180, 180)})
    if r["camera"].get("kind", "mono") != "stereo":
        raise ConfigError("robot.camera.kind", r["camera"].get("kind", "mono"), "the spatial arm moves in depth, "
                          "which one camera cannot see: choose robot/camera=stereo")


def _validate_sensors(r: Mapping[str, Any]) -> None:
    cam = r["camera"]
    kind, baseline = cam.get("kind", "mono"), cam.get("baseline")
    if kind not in CAMERAS:
        raise ConfigError("robot.camera.kind", kind, f"choose one of {', '.join(CAMERAS)} (robot/camera=stereo)")
    if kind == "mono" and baseline is not None:
        raise ConfigError("robot.camera.baseline", baseline, "only with robot/camera=stereo (leave it null)")
    if kind == "stereo" and (isinstance(baseline, bool) or not isinstance(baseline, (int, float))
                             or not (math.isfinite(baseline) and 0 < baseline <= 10)):
        raise ConfigError("robot.camera.baseline", baseline, "must be a distance in (0, 10] m between the rig's "
                          "two cameras (a ZED 2's is 0.12)")
    check_positive(cam, "robot.camera", "width", "height", "focal_px", "distance")
    check_non_negative(cam, "robot.camera", "noise_px", "quantization_px")
    check_pair(cam["view_center"], "robot.camera.view_center")
    _delay(cam["delay_periods"], given_as(cam, "robot.camera", "delay_periods"))
    _delay(r["encoder"]["delay_periods"], given_as(r["encoder"], "robot.encoder", "delay_periods"))


def validate_controller(c: Mapping[str, Any]) -> None:
    if c["name"] not in available_controllers():
        raise ConfigError("controller.name", c["name"], f"unknown controller; choose one of {available_controllers()}")
    if c.get("delay_periods") is not None:
        _delay(c["delay_periods"], given_as(c, "controller", "delay_periods"))
    if "rotation_amplitude_deg" in c:  # the coarse maps: their ranges are declared with their settings
        from cerebellum_lab.control.classical import coarse_settings

        coarse_settings(c)


def require_planar(robot: Any, key: str, value: Any, what: str,
                   instead: str = "on robot=ur3_spatial choose controller=jacobian, smith or dm_paper3d") -> None:
    """A ConfigError naming ``key`` when ``what`` (a controller, a grade) meets a spatial arm."""
    if getattr(robot, "task_dim", 2) != 2:
        raise ConfigError(key, value, f"{what} works in the camera's plane, not yet on a spatial arm "
                          f"(a {robot.task_dim}-D task space); {instead}")


def check_in_workspace(robot: PlanarArm, points: np.ndarray, margin: float, key: str, value: Any,
                       what: str, segments_from: np.ndarray | None = None) -> None:
    """ConfigError on ``key`` unless every point (and segment from ``segments_from``) is in the workspace."""
    for p in np.atleast_2d(points):
        ok = robot.in_workspace(p, margin) if segments_from is None else robot.segment_in_workspace(
            segments_from, p, margin)
        if not ok:
            where = ", ".join(f"{c:.3f}" for c in p)
            near = "the default [0.32, 0.19]" if len(p) == 2 else "the task's default center"
            raise ConfigError(key, value, f"{what} leaves the joint-limited workspace at "
                              f"({where}) m (margin {np.degrees(margin):g} deg); move it inside, e.g. near {near}")


def check_camera_view(robot: PlanarArm, camera: Any) -> None:
    """The whole joint-limited workspace must project inside the image (else the marker gets lost)."""
    n = robot.lower.shape[0]
    per_joint = max(2, min(9, int(4096 ** (1.0 / n))))  # a grid over the joint range of at most ~4096 points
    s = np.linspace(0.0, 1.0, per_joint)
    for fractions in itertools.product(s, repeat=n):
        q = robot.lower + np.asarray(fractions) * (robot.upper - robot.lower)
        if not camera.in_view(camera.project(robot.fk(q))):
            raise ConfigError("robot.camera", "...", "the joint-limited workspace does not fit in the image; "
                              "increase robot.camera.distance or lower focal_px, or move view_center")


def check_numbers_finite(config: Any, path: str = "") -> None:
    """Every number anywhere in the config is finite: NaN or inf is never a setting (its key is named)."""
    if isinstance(config, Mapping):
        for key, value in config.items():
            if path == "" and key == "hydra":
                continue
            check_numbers_finite(value, f"{path}.{key}" if path else str(key))
    elif isinstance(config, (list, tuple)):
        for k, value in enumerate(config):
            check_numbers_finite(value, f"{path}.{k}")
    elif isinstance(config, float) and not math.isfinite(config):
        raise ConfigError(path, config, "must be a finite number")
