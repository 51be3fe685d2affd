"""The stereo rig's error against depth (not a test): prints one JSON line per depth.

The rig of ``robot/camera=stereo`` (``configs/robot/camera/stereo.yaml`` over ``configs/robot/ur3.yaml``: 1280 ×
1024 px, f = 1300 px, baseline 0.12 m, 0.2 px noise and a 0.1 px grid per view) looks at one point on its axis
from each depth; ``--samples`` noisy pixel pairs are triangulated (linear DLT). Each line gives the measured
standard deviation of the depth (along the optical axes) and across the view (x), in mm, beside the first-order
formulas Z²/(f·B)·√2·σ and Z/f·σ/√2 (noise only: the grid adds about 0.1/√12 px per view), and, at the UR3's
0.9 m, the mono camera's plane error for comparison (it knows the plane, the rig does not).

Run from the repository root: ``python benchmarks/stereo_depth.py [--samples 20000] [--depths 0.5 0.9 1.5 2 3]``.
"""

from __future__ import annotations

import argparse

import numpy as np
from common import compose, emit, environment

from cerebellum_lab.robot.camera import PinholeCamera
from cerebellum_lab.robot.stereo_camera import StereoCamera

PLANE_Y = 0.19425  # the UR3's marker plane (configs/robot/ur3.yaml)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=20000)
    parser.add_argument("--depths", type=float, nargs="+", default=[0.5, 0.9, 1.5, 2.0, 3.0])
    args = parser.parse_args()
    cam = compose(["robot/camera=stereo"])["robot"]["camera"]
    emit({"figure": "environment", **environment()})
    centre = np.array([cam["view_center"][0], PLANE_Y, cam["view_center"][1]])
    for depth in args.depths:
        rng = np.random.default_rng(0)
        rig = StereoCamera(cam["width"], cam["height"], cam["focal_px"], depth, cam["view_center"], PLANE_Y,
                           cam["baseline"], cam["noise_px"], cam["quantization_px"], rng)
        points = np.array([rig.to_world(rig.measure_world(centre)) for _ in range(args.samples)])
        record = {"figure": "stereo_error_vs_depth", "depth_m": depth, "baseline_m": cam["baseline"],
                  "focal_px": cam["focal_px"], "noise_px": cam["noise_px"], "quantization_px": cam["quantization_px"],
                  "samples": args.samples,
                  "depth_std_mm": round(1e3 * float(points[:, 1].std()), 4),
                  "depth_std_formula_mm": round(1e3 * rig.depth_error_std(depth), 4),
                  "lateral_std_mm": round(1e3 * float(points[:, 0].std()), 4),
                  "lateral_std_formula_mm": round(1e3 * depth / rig.f * rig.noise_px / np.sqrt(2.0), 4),
                  "depth_bias_mm": round(1e3 * float(points[:, 1].mean() - centre[1]), 4)}
        mono = PinholeCamera(cam["width"], cam["height"], cam["focal_px"], depth, cam["view_center"], PLANE_Y,
                             cam["noise_px"], cam["quantization_px"], np.random.default_rng(0))
        xy = np.array(cam["view_center"])
        plane = np.array([mono.to_plane(mono.measure(xy)) for _ in range(args.samples)])
        record["mono_plane_std_mm"] = round(1e3 * float(plane[:, 0].std()), 4)
        emit(record)


if __name__ == "__main__":
    main()
