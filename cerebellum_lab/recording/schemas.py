"""Schemas of the channels the run recorder writes.

Why these names
---------------
Foxglove picks a panel renderer for a channel purely by the *schema name*; the schema text is only
used to describe fields. So wherever a Foxglove type fits, the name below is the exact Foxglove name,
and its JSON Schema is generated from the installed foxglove SDK's own definition of the type
(:mod:`cerebellum_lab.recording.sdk_schemas`: the SDK ships protobuf descriptors, not JSON Schema
text), with Foxglove's ``required`` lists. Messages stay JSON: our reader, ``mcap cat``, jq and the
notebooks read them, and Foxglove decodes JSON channels as it does protobuf ones.

=======================  ==========================  ============================================
method / topic            schema name                 why
=======================  ==========================  ============================================
``point`` (positions)     ``foxglove.PoseInFrame``    A position with timestamp and frame, in the
                                                      3-D world frame (a plane point is mapped by
                                                      the recorder's ``plane``, see
                                                      :class:`~cerebellum_lab.recording.mcap_writer.Plane`).
                                                      Foxglove also has ``foxglove.Point3InFrame``,
                                                      but its docs list no panel support, while
                                                      PoseInFrame is drawn by the 3D panel (with a
                                                      history trail: the end-effector path).
                                                      Orientation is the identity quaternion. Plot
                                                      paths: ``/ee/true.pose.position.x``.
``transforms`` (``/tf``)  ``foxglove.FrameTransforms``  The arm's link frames: the 3D panel's
                                                      transform tree, which moves the URDF model.
``vector`` (<=3-D)        ``foxglove.Vector3``        Foxglove's vector type (``Velocity3`` is
                                                      deprecated in favour of it). It has no
                                                      timestamp field, so the MCAP log time is the
                                                      time; 1-D/2-D values are zero-padded.
``vector`` (>3-D)         ``cerebellum_lab.VectorN``  No Foxglove n-D vector exists.
``joint_state``           ``foxglove.JointStates``    Foxglove's joint-state type. The ROS name
                                                      ``sensor_msgs/JointState`` is matched by name
                                                      too, but it describes a ROS message layout
                                                      (``header.stamp``), so the Foxglove one is
                                                      preferred.
``event``                 ``foxglove.Log``            The Log panel; level enum as Foxglove's.
``robot_description``     ``std_msgs/String``         The 3D panel loads a URDF from a topic named
                                                      ``…/robot_description`` whose schema is
                                                      ``std_msgs/String`` (field ``data``); no
                                                      Foxglove type exists for it in SDK 0.30.
``values``                ``cerebellum_lab.values.<topic>``  generic, built from the keys.
``spikes``                ``cerebellum_lab.SpikeRaster``     no Foxglove equivalent; with
                                                      ``spikes="compact"`` a protobuf
                                                      ``cerebellum_lab.SpikeBitmap``
                                                      (:mod:`cerebellum_lab.recording.spikes`).
=======================  ==========================  ============================================

Every schema here that has a time field uses Foxglove's ``timestamp: {sec, nsec}``; the own schemas
carry it too, so all messages plot the same way in Foxglove.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

from .sdk_schemas import foxglove_json_schema

#: Schema encoding and message encoding of every JSON channel.
SCHEMA_ENCODING = "jsonschema"
MESSAGE_ENCODING = "json"


def _time(description: str) -> dict[str, Any]:
    """Foxglove's ``time`` sub-schema (identical in every Foxglove schema that has a timestamp)."""
    return {
        "type": "object",
        "title": "time",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
        },
        "description": description,
    }


# --- Foxglove schemas (generated from the foxglove SDK's descriptors) -----------------------------

POSE_IN_FRAME: dict[str, Any] = foxglove_json_schema("PoseInFrame")
VECTOR3: dict[str, Any] = foxglove_json_schema("Vector3")
JOINT_STATES: dict[str, Any] = foxglove_json_schema("JointStates")
LOG: dict[str, Any] = foxglove_json_schema("Log")
FRAME_TRANSFORMS: dict[str, Any] = foxglove_json_schema("FrameTransforms")
#: A camera's intrinsics and projection (the Image panel draws annotations on it; the 3D panel its frustum).
CAMERA_CALIBRATION: dict[str, Any] = foxglove_json_schema("CameraCalibration")
#: Shapes in pixel coordinates: the marker's detected centroid in each view of the stereo rig.
IMAGE_ANNOTATIONS: dict[str, Any] = foxglove_json_schema("ImageAnnotations")

#: Foxglove's LogLevel enum (``foxglove.LogLevel``), from the generated schema.
LOG_LEVELS: dict[str, int] = {alt["title"].lower(): alt["const"] for alt in LOG["properties"]["level"]["oneOf"]}
#: Accepted spellings that map onto the enum above.
LOG_LEVEL_ALIASES: dict[str, str] = {"warn": "warning", "critical": "fatal"}

#: What the 3D panel's URDF layer reads from a ``robot_description`` topic: ROS's std_msgs/String.
ROBOT_DESCRIPTION: dict[str, Any] = {
    "title": "std_msgs/String",
    "description": "A robot description (URDF XML) in ``data``: Foxglove's 3D panel loads it as a URDF layer.",
    "type": "object",
    "properties": {"data": {"type": "string", "description": "URDF XML"}},
    "required": ["data"],
}


# --- own schemas (no Foxglove equivalent) ---------------------------------------------------------

VECTOR_N: dict[str, Any] = {
    "title": "cerebellum_lab.VectorN",
    "description": "A timestamped n-dimensional vector (e.g. a joint-velocity command).",
    "type": "object",
    "properties": {
        "timestamp": _time("Simulated time of the vector"),
        "values": {"type": "array", "items": {"type": "number"}, "description": "Vector components"},
    },
    "required": ["timestamp", "values"],
}

#: ``steps`` are counted from the iteration's first step (0 … steps per iteration − 1, the network's
#: 1-ms steps), so a spike's simulated time is ``timestamp + steps[i] · 1 ms``; ``first_step`` is the
#: network's absolute step at that first step (teaching and settling steps advance the network between
#: the control periods, so the absolute step is not the loop's time). Logs written before ``first_step``
#: existed carry absolute steps and no ``first_step``: ``first_step + steps`` is absolute in both.
SPIKE_RASTER: dict[str, Any] = {
    "title": "cerebellum_lab.SpikeRaster",
    "description": "Spikes of one network iteration: spike i is neuron neurons[i] at step steps[i], steps "
    "counted from the first step of the iteration (0 = the iteration's first 1-ms step, whose simulated "
    "time is the timestamp); first_step is the network's absolute step at that first step.",
    "type": "object",
    "properties": {
        "timestamp": _time("Simulated time of the start of the network iteration"),
        "first_step": {
            "type": "integer",
            "minimum": 0,
            "description": "The network's absolute step index at the iteration's first step",
        },
        "steps": {
            "type": "array",
            "items": {"type": "integer", "minimum": 0},
            "description": "Step index within the iteration (0 = its first step)",
        },
        "neurons": {
            "type": "array",
            "items": {"type": "integer", "minimum": 0},
            "description": "Neuron index",
        },
    },
    "required": ["timestamp", "first_step", "steps", "neurons"],
}

#: Schema name prefix of the generic ``values`` channels.
VALUES_PREFIX = "cerebellum_lab.values"

#: Kinds of a ``values`` field: (JSON-schema of the field, numpy dtype on reading).
VALUE_KINDS: dict[str, dict[str, Any]] = {
    "number": {"type": "number"},
    "integer": {"type": "integer"},
    "boolean": {"type": "boolean"},
    "number_array": {"type": "array", "items": {"type": "number"}},
}


def values_schema_name(topic: str) -> str:
    """Schema name of a ``values`` topic.

    E.g. ``/controller/internals`` → ``cerebellum_lab.values.controller.internals``.

    One name per topic because each topic's schema is built from its own keys.
    """
    parts = [p for p in topic.strip("/").split("/") if p]
    return ".".join([VALUES_PREFIX, *parts]) if parts else VALUES_PREFIX


def values_schema(topic: str, kinds: Mapping[str, str]) -> dict[str, Any]:
    """Build the JSON schema of a ``values`` topic from its field kinds (keys of :data:`VALUE_KINDS`)."""
    properties: dict[str, Any] = {"timestamp": _time("Simulated time of the values")}
    for key, kind in kinds.items():
        properties[key] = copy.deepcopy(VALUE_KINDS[kind])
    return {
        "title": values_schema_name(topic),
        "description": f"Controller values logged on {topic}",
        "type": "object",
        "properties": properties,
        "required": ["timestamp", *kinds],
    }


#: Fixed schemas by name (``values`` schemas are built per topic).
SCHEMAS: dict[str, dict[str, Any]] = {
    s["title"]: s
    for s in (POSE_IN_FRAME, VECTOR3, JOINT_STATES, LOG, FRAME_TRANSFORMS, ROBOT_DESCRIPTION, VECTOR_N, SPIKE_RASTER)
}

#: Which schema name each recorder method writes (for vectors: <=3-D / >3-D).
SCHEMA_OF_METHOD: dict[str, str | tuple[str, str]] = {
    "joint_state": JOINT_STATES["title"],
    "point": POSE_IN_FRAME["title"],
    "vector": (VECTOR3["title"], VECTOR_N["title"]),
    "event": LOG["title"],
    "transforms": FRAME_TRANSFORMS["title"],
    "robot_description": ROBOT_DESCRIPTION["title"],
    "spikes": SPIKE_RASTER["title"],
    "values": VALUES_PREFIX + ".<topic>",
}

__all__ = [
    "FRAME_TRANSFORMS",
    "JOINT_STATES",
    "LOG",
    "LOG_LEVELS",
    "LOG_LEVEL_ALIASES",
    "MESSAGE_ENCODING",
    "POSE_IN_FRAME",
    "ROBOT_DESCRIPTION",
    "SCHEMAS",
    "SCHEMA_ENCODING",
    "SCHEMA_OF_METHOD",
    "SPIKE_RASTER",
    "VALUE_KINDS",
    "VALUES_PREFIX",
    "VECTOR3",
    "VECTOR_N",
    "values_schema",
    "values_schema_name",
]
