"""The Foxglove layout of a run log (``foxglove/cerebellum_lab.json``), built from the foxglove SDK's
typed panel configs.

Why generated: the SDK's ``foxglove.layouts`` classes are generated from Foxglove's own layout
schema, so every panel setting below has the key Foxglove reads (``followTf``, ``xValuePath``, …).
The file is in the form Foxglove's "Import layout from file…" takes and "Export…" writes
(``configById`` + a ``layout`` split tree, as in Foxglove Studio's default layout); the SDK's
``Layout.to_json`` writes its newer ``content`` form instead, so only the panel configs come from it.

Panels: a 3D panel (the URDF from ``/robot_description`` posed by ``/tf``, and the current true,
camera and target poses), an x–z plot of the paths in the arm's plane (Foxglove draws a
``PoseInFrame`` without a trail, and a path topic would grow with every period), plots of ẋ_ref,
ẋ_cmd (the DM's input) and ẋ_pred per axis, e_pred, and the DCN raster (a scatter of
``/cerebellum/dcn_spikes.neurons[:]`` at each period, JSON spikes only). The spatial arm's layout
(``foxglove/cerebellum_lab_3d.json``, :func:`foxglove_layout_3d`) has the 3-D view, an Image panel per stereo view
(the marker's pixel on its calibration) and the world x, y, z. Regenerate both with
``python -m cerebellum_lab.recording.layout``.
"""

from __future__ import annotations

import json
from typing import Any

from cerebellum_lab.paths import SHARE_DIR

#: Where the layout is kept: package data (the wheel ships it); a checkout's foxglove/ links there.
LAYOUT_FILE = SHARE_DIR / "foxglove" / "cerebellum_lab.json"
#: The spatial arm's layout (robot=ur3_spatial, experiment=paper3d/*): the 3-D view, both cameras, x, y, z.
LAYOUT_3D_FILE = SHARE_DIR / "foxglove" / "cerebellum_lab_3d.json"

_INTERNALS = "/controller/internals"


def _plain(model: Any) -> dict[str, Any]:
    """An SDK layout model as a plain dict (unset settings left out, as the SDK writes them)."""
    return json.loads(model.to_json())


def _scene(target: tuple[float, float, float] = (0.25, 0.19, 0.2), phi: float = 75.0) -> dict[str, Any]:
    import foxglove.layouts as fl

    pose = fl.BaseRendererPoseTopicSettings
    config = fl.ThreeDeeConfig(
        follow_tf="world",
        follow_mode="follow-none",
        camera_state=fl.ThreeDeeCameraState(perspective=True, distance=1.2, phi=phi, theta_offset=-90.0,
                                            target=(0.0, 0.0, 0.0), target_offset=target,
                                            target_orientation=(0.0, 0.0, 0.0, 1.0), fovy=45.0, near=0.01,
                                            far=100.0),
        topics={
            "/robot_description": fl.BaseRendererUrdfTopicSettings(visible=True, control_mode="transforms",
                                                                    display_mode="auto"),
            "/ee/true": pose(visible=True, type="axis", axis_scale=0.03),
            "/ee/camera": pose(visible=True, type="arrow", color="#ffa500"),
            "/target": pose(visible=True, type="arrow", color="#e53935"),
        },
        layers={"grid": fl.BaseRendererGridLayerSettings(visible=True, instance_id="grid", frame_id="world",
                                                         size=1.0, divisions=10)},
    )
    return _plain(config) | {"foxglovePanelTitle": "UR3 (/tf + URDF) and poses"}


def _plot(title: str, series: list[tuple[str, str]], points: bool = False, x_paths: list[str] | None = None,
          y_label: str | None = None) -> dict[str, Any]:
    import foxglove.layouts as fl

    paths = [fl.PlotSeries(value=value, label=label, enabled=True, timestamp_method="receiveTime",
                           show_line=not points, x_value_path=x_paths[i] if x_paths else None)
             for i, (value, label) in enumerate(series)]
    config = fl.PlotConfig(paths=paths, show_legend=True, legend_display="floating", show_x_axis_labels=True,
                           show_y_axis_labels=True, is_synced=x_paths is None,
                           x_axis_val="custom" if x_paths else "timestamp", y_axis_label=y_label)
    return _plain(config) | {"foxglovePanelTitle": title}


def foxglove_layout() -> dict[str, Any]:
    """The layout as Foxglove's layout JSON (``configById``, ``layout``, ``globalVariables``, …)."""
    panels = {
        "3D!arm": _scene(),
        "Plot!paths": _plot("paths in the arm's plane (world x–z, m)",
                            [("/ee/true.pose.position.z", "true"), ("/ee/camera.pose.position.z", "camera"),
                             ("/target.pose.position.z", "target")],
                            x_paths=["/ee/true.pose.position.x", "/ee/camera.pose.position.x",
                                     "/target.pose.position.x"], y_label="z [m]"),
    }
    # /velocity/reference is a world-frame vector (the plane's y is the world's z); the controller's
    # internals are in the plane's two coordinates
    for axis, world, k, name in (("x", "x", 0, "x"), ("y", "z", 1, "y (world z)")):
        panels[f"Plot!xdot_{axis}"] = _plot(
            f"ẋ_ref, ẋ_cmd, ẋ_pred — {name} [m/s]",
            [(f"/velocity/reference.{world}", "ẋ_ref"), (f"{_INTERNALS}.x_dot_dm_input[{k}]", "ẋ_cmd (DM input)"),
             (f"{_INTERNALS}.x_dot_pred[{k}]", "ẋ_pred")])
    panels["Plot!e_pred"] = _plot("e_pred [m/s]", [(f"{_INTERNALS}.e_pred[0]", "e_pred x"),
                                                   (f"{_INTERNALS}.e_pred[1]", "e_pred y")])
    panels["Plot!dcn"] = _plot("DCN raster (neuron per 80-ms period; needs recording.spikes=json)",
                               [("/cerebellum/dcn_spikes.neurons[:]", "DCN spikes")], points=True,
                               y_label="DCN neuron")
    plots = {"first": "Plot!xdot_x", "second": {"first": "Plot!xdot_y", "second": {
        "first": "Plot!e_pred", "second": "Plot!dcn", "direction": "column", "splitPercentage": 50},
        "direction": "column", "splitPercentage": 33.3}, "direction": "column", "splitPercentage": 25}
    left = {"first": "3D!arm", "second": "Plot!paths", "direction": "column", "splitPercentage": 65}
    return {
        "configById": panels,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1},
        "layout": {"first": left, "second": plots, "direction": "row", "splitPercentage": 55},
    }


def _camera_view(view: str) -> dict[str, Any]:
    """An Image panel of one stereo view: the marker's measured pixel (``foxglove.ImageAnnotations``) drawn in the
    view's frame, whose size and intrinsics come from its ``foxglove.CameraCalibration`` (no image is logged)."""
    import foxglove.layouts as fl

    config = fl.ImageConfig(image_mode=fl.ImageModeConfig(
        calibration_topic=f"/camera/{view}/calibration",
        annotations={f"/camera/{view}/marker": fl.ImageAnnotationSettings(visible=True)}))
    return _plain(config) | {"foxglovePanelTitle": f"{view} camera: the marker's pixel (calibration frame)"}


def foxglove_layout_3d(cerebellum: str = "cerebellum3d") -> dict[str, Any]:
    """The spatial arm's layout: the 3-D view (the arm, the true, measured and target poses, seen from above the
    rig), the two cameras' pixels, the end effector's world x, y, z against the target's, ẋ_ref per axis, e_pred
    per axis and the DCN raster of ``cerebellum`` (the network that names its topic)."""
    panels = {"3D!arm": _scene(target=(0.30, 0.19, 0.20), phi=60.0),
              "Image!left": _camera_view("left"), "Image!right": _camera_view("right")}
    for axis in "xyz":
        panels[f"Plot!{axis}"] = _plot(f"world {axis} [m]: true, measured, target",
                                       [(f"/ee/true.pose.position.{axis}", "true"),
                                        (f"/ee/camera.pose.position.{axis}", "stereo"),
                                        (f"/target.pose.position.{axis}", "target")])
    panels["Plot!xdot"] = _plot("ẋ_ref [m/s]", [(f"/velocity/reference.{a}", f"ẋ_ref {a}") for a in "xyz"])
    panels["Plot!e_pred"] = _plot("e_pred [m/s]", [(f"{_INTERNALS}.e_pred[{k}]", f"e_pred {a}")
                                                   for k, a in enumerate("xyz")])
    panels["Plot!dcn"] = _plot("DCN raster (neuron per 80-ms period; needs recording.spikes=json)",
                               [(f"/{cerebellum}/dcn_spikes.neurons[:]", "DCN spikes")], points=True,
                               y_label="DCN neuron")
    cameras = {"first": "Image!left", "second": "Image!right", "direction": "row", "splitPercentage": 50}
    left = {"first": "3D!arm", "second": cameras, "direction": "column", "splitPercentage": 60}
    axes = {"first": "Plot!x", "second": {"first": "Plot!y", "second": "Plot!z", "direction": "column",
                                          "splitPercentage": 50}, "direction": "column", "splitPercentage": 33.3}
    learning = {"first": "Plot!xdot", "second": {"first": "Plot!e_pred", "second": "Plot!dcn", "direction": "column",
                                                 "splitPercentage": 50}, "direction": "column", "splitPercentage": 33.3}
    right = {"first": axes, "second": learning, "direction": "row", "splitPercentage": 50}
    return {"configById": panels, "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1},
            "layout": {"first": left, "second": right, "direction": "row", "splitPercentage": 45}}


def layout_text(layout: dict[str, Any] | None = None) -> str:
    """A layout file's text (stable: sorted keys, two-space indent, final newline); the planar one by default."""
    return json.dumps(foxglove_layout() if layout is None else layout, indent=2, ensure_ascii=False,
                      sort_keys=True) + "\n"


def main() -> None:
    LAYOUT_FILE.parent.mkdir(parents=True, exist_ok=True)
    for path, layout in ((LAYOUT_FILE, foxglove_layout()), (LAYOUT_3D_FILE, foxglove_layout_3d())):
        path.write_text(layout_text(layout), encoding="utf-8")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
