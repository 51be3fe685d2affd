"""The behaviour of a run in NWB: the arm's motion, the velocities the controllers used, and one trial per goal.

What goes where (every series on the loop's clock: simulated seconds from the run's start, the
``t`` of the control period that logged it):

=========================================  ==============================================================
NWB, in ``processing/behavior``             from the run's ``log.mcap``
=========================================  ==============================================================
``position`` (``Position``):                ``SpatialSeries`` in the world frame (metres; the robot's base
  ``end_effector``, ``camera``, ``target``  frame, z up; the task plane is x–z): the marker's true
                                           position, the camera's (delayed) reading of it, the target
``reference_velocity``                     ẋ_ref, the target generator's velocity (world frame, m/s)
``camera_velocity``                        the camera's velocity estimate (world frame, m/s)
``dm_input_velocity``                      ẋ_cmd, the task-space velocity the DM was asked for: the
                                           Smith predictor's corrected input (``dm_cb``), ẋ_ref itself for
                                           the DM alone (world frame, m/s)
``cerebellum_prediction``                  ẋ_cereb, the cerebellum's predicted motion of the issued
                                           command (``dm_cb`` only; world frame, m/s)
``joint_velocity_command``                 θ̇_cmd, the command sent to the joints (rad/s, one column
                                           per joint)
``joint_angles``                           θ, the arm's joint angles (rad)
=========================================  ==============================================================

A series sampled every period is written with ``starting_time`` and ``rate`` (nwbinspector asks for that
where timestamps are regular); one with gaps (the velocities skip the period that repositions the arm)
keeps its ``timestamps``. The ``trials`` table has one row per reach (random and radial: start, stop, the
target, whether it was reached, the max deviation from the straight line) or per lap of the contour (its
filtered max contour error; reached: no point skipped), from the run's ``summary.json``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from cerebellum_lab.recording.frames import Plane

#: The rounding nwbinspector's check_regular_timestamps uses (decimals of a second).
REGULAR_DECIMALS = 9
#: The velocities in the world frame: (series name, log topic, field, description). A field of
#: ``/controller/internals`` is in plane coordinates and is mapped to the world here.
VELOCITIES = (
    ("reference_velocity", "/velocity/reference", "xyz", "ẋ_ref: the target generator's reference velocity, "
     "from the camera's (delayed) position"),
    ("camera_velocity", "/velocity/camera", "xyz", "the camera's velocity estimate (difference of two delayed "
     "readings over one period)"),
    ("dm_input_velocity", "/controller/internals", "x_dot_dm_input", "ẋ_cmd: the task-space velocity the DM was "
     "asked for (the Smith predictor's corrected input)"),
    ("cerebellum_prediction", "/controller/internals", "x_dot_cereb", "ẋ_cereb: the cerebellum's prediction of "
     "the motion the issued command causes"),
)
POSITIONS = (
    ("end_effector", "/ee/true", "the marker's true position"),
    ("camera", "/ee/camera", "the camera's reading of the marker: delayed by the camera delay, with its noise"),
    ("target", "/target", "the current goal: a reach's target, or the contour point being tracked"),
)


def timing(t: np.ndarray) -> dict[str, Any]:
    """``starting_time`` and ``rate`` where ``t`` is regular (to 1 ns, as nwbinspector judges), else
    ``timestamps``: the arguments a TimeSeries takes for its clock."""
    t = np.asarray(t, dtype=np.float64)
    if t.size > 2 and np.unique(np.diff(t).round(REGULAR_DECIMALS)).size == 1 and t[1] > t[0]:
        return {"starting_time": float(t[0]), "rate": float(1.0 / (t[1] - t[0]))}
    return {"timestamps": t}


def _vectors_in_world(values: np.ndarray, plane: Plane) -> np.ndarray:
    """Task-plane vectors [K, 2] as world vectors [K, 3] (a vector has no origin: x·u + y·v)."""
    return np.asarray(values, np.float64) @ np.array([plane.u, plane.v], dtype=np.float64)


def _velocities(log: Mapping[str, Mapping[str, np.ndarray]]) -> list[tuple[str, str, str, str]]:
    """The :data:`VELOCITIES` the log holds. Where the controller logs no DM input of its own (the DM alone),
    the DM was asked for ẋ_ref itself, and ``dm_input_velocity`` is that."""
    def held(topic: str, field: str) -> bool:
        return topic in log and field in log[topic] and len(log[topic]["t"]) > 0

    found = [v for v in VELOCITIES if held(v[1], v[2])]
    if not held("/controller/internals", "x_dot_dm_input") and held("/velocity/reference", "xyz"):
        found.append(("dm_input_velocity", "/velocity/reference", "xyz",
                      "ẋ_cmd: the task-space velocity the DM was asked for; without a Smith predictor, ẋ_ref"))
    return found


def add_behavior(nwb: Any, log: Mapping[str, Mapping[str, np.ndarray]], plane: Plane,
                 joint_names: list[str]) -> list[str]:
    """The ``behavior`` processing module from the log's topics; returns the names of the series written.

    A series of fewer samples than columns (a run of one or two periods) would read as transposed
    (nwbinspector's check_data_orientation): it is left out, and the module's description names it."""
    from pynwb.base import TimeSeries
    from pynwb.behavior import Position, SpatialSeries

    positions: list[Any] = []
    series: list[Any] = []
    too_short: list[str] = []

    def timed(t: np.ndarray, data: np.ndarray, name: str) -> dict[str, Any] | None:
        if not len(t) or (data.ndim == 2 and data.shape[0] < data.shape[1]):
            if len(t):
                too_short.append(name)
            return None
        return {"name": name, "data": data, **timing(t)}

    for name, topic, description in POSITIONS:
        fields = log.get(topic)
        made = None if fields is None else timed(fields["t"], np.asarray(fields["xyz"], np.float64), name)
        if made is not None:
            positions.append(SpatialSeries(**made, reference_frame="world: the robot's base frame (x forward, z up); "
                                           "the task plane is the x–z plane at the robot's plane_y", unit="meters",
                                           description=description))
    for name, topic, field, description in _velocities(log):
        values = np.asarray(log[topic][field], np.float64)
        made = timed(log[topic]["t"], values if field == "xyz" else _vectors_in_world(values, plane), name)
        if made is not None:
            series.append(TimeSeries(**made, unit="m/s", description=f"{description}; world frame (x, y, z)"))
    joints = ", ".join(joint_names)
    for name, topic, field, unit, description in (
            ("joint_velocity_command", "/velocity/command", "values", "rad/s",
             f"θ̇_cmd: the joint velocities commanded, one column per joint ({joints})"),
            ("joint_angles", "/joint_states", "position", "radians", f"θ: the arm's joint angles ({joints})")):
        fields = log.get(topic)
        made = None if fields is None else timed(fields["t"], np.asarray(fields[field], np.float64), name)
        if made is not None:
            series.append(TimeSeries(**made, unit=unit, description=description))
    description = ("The arm's motion and the velocities the controllers used, on the loop's clock (simulated "
                   "seconds from the run's start).")
    if too_short:
        description += (f" Left out, with fewer samples than columns (a run too short to read as a time series): "
                        f"{', '.join(too_short)}.")
    if not positions and not series:
        return []
    module = nwb.create_processing_module("behavior", description)
    if positions:
        module.add(Position(name="position", spatial_series=positions))
    for one in series:
        module.add(one)
    return [p.name for p in positions] + [one.name for one in series]


def trial_rows(summary: Mapping[str, Any], plane: Plane) -> list[dict[str, Any]]:
    """One row per reach, or one for a contour lap, from a run's ``summary.json`` (none for other tasks)."""
    if isinstance(summary.get("reaches"), list):
        return [{"start_time": float(r["t_start"]), "stop_time": float(r["t_end"]), "label": str(r["label"]),
                 "target": plane.to_world([float(v) for v in r["target"]]), "reached": bool(r["reached"]),
                 "max_deviation": float(r["max_deviation_mm"]) / 1e3}
                for r in summary["reaches"] if r.get("t_end") is not None]
    if summary.get("max_error_mm") is not None and summary.get("completion_time_s") is not None:
        center = [float(v) for v in summary.get("contour_center") or [np.nan, np.nan]]
        return [{"start_time": 0.0, "stop_time": float(summary["completion_time_s"]), "label": "contour lap",
                 "target": plane.to_world(center), "reached": int(summary.get("skipped_points", 0)) == 0,
                 "max_deviation": float(summary["max_error_mm"]) / 1e3}]
    return []


def add_trials(nwb: Any, summary: Mapping[str, Any], plane: Plane) -> int:
    """The ``trials`` table (see the module's doc); returns its rows."""
    rows = trial_rows(summary, plane)
    if not rows:
        return 0
    nwb.add_trial_column("label", "the goal, as the run's summary names it")
    nwb.add_trial_column("target", "the target (a reach) or the contour's centre (a lap), world frame (m)")
    nwb.add_trial_column("reached", "a reach: the target was reached within the tolerance before its timeout; a "
                         "lap: no contour point was skipped")
    nwb.add_trial_column("max_deviation", "a reach: its max deviation from the straight line start → target; a "
                         "lap: its max (filtered) contour error, the paper's measure (m)")
    for row in rows:
        nwb.add_trial(**row)
    return len(rows)


__all__ = ["POSITIONS", "VELOCITIES", "add_behavior", "add_trials", "timing", "trial_rows"]
