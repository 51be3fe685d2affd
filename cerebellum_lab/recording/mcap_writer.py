"""MCAP run recorder: JSON messages on JSON-schema channels that Foxglove opens directly (and, with
``spikes="compact"``, spike bitmaps as protobuf, which it decodes too).

Time
    Every ``t_s`` is *simulated* time in seconds (>= 0). It becomes the MCAP ``log_time`` and
    ``publish_time`` in integer nanoseconds (``round(t_s * 1e9)``) and the Foxglove
    ``timestamp: {sec, nsec}`` field, so a reader gets times back at 1 ns resolution.

Surviving a kill
    Messages collect in an in-memory chunk (mcap's default 1 MiB chunks compress well). Before a
    message whose time lies ``flush_every_s`` or more after the first message of the open chunk,
    that chunk is closed, written and the file object flushed (``mcap.writer.Writer.flush``). So
    every chunk spans less than ``flush_every_s`` of simulated time, and a run killed mid-way loses
    at most that last stretch; everything before is a sequence of complete, CRC-checked chunks that
    :func:`cerebellum_lab.recording.read_run` reads without a footer. (A flush to the OS survives a
    killed process, not a power cut: no fsync.)
    ``Writer.finish()`` (summary, indexes, footer) runs in :meth:`McapRecorder.close`, which the
    context manager calls even when the body raises.

Values
    numpy arrays/scalars are accepted anywhere; non-finite floats are written as JSON ``null``
    (``NaN`` is not valid JSON and would make Foxglove drop the message) and read back as NaN.

3-D
    Positions go out in the world frame (``frame_id``): a 2-D plane point is mapped through the
    recorder's :class:`~cerebellum_lab.recording.frames.Plane`, which the point channels also carry
    in their metadata (``plane``) so that ``read_run`` gives plane coordinates back (``xy``).
    :meth:`McapRecorder.transforms` writes the link frames (``/tf``), and
    :meth:`McapRecorder.robot_description` the URDF (a ``/robot_description`` message and an
    attachment), which together let Foxglove's 3D panel draw the moving arm.

Why mcap's writer, not the foxglove SDK's
    The SDK's ``open_mcap`` writes through a logging ``Context`` whose typed channels encode
    protobuf (which neither our JSON reader nor jq read) and which keeps every ``Channel`` ever made
    in a module-level registry; for JSON channels it offers nothing this writer lacks. mcap's
    ``Writer`` (Foxglove's reference MCAP library) gives explicit log/publish times and sequences
    and the chunk-by-simulated-time flushing that the kill-safety tests pin down. The SDK is used
    for what it defines: the Foxglove message types (:mod:`cerebellum_lab.recording.sdk_schemas`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import IO, Any

import numpy as np
from mcap.writer import CompressionType, Writer
from numpy.typing import ArrayLike

from . import schemas as sc
from . import spikes as sp
from .frames import LinkFrame, Plane, frame_transforms

LIBRARY = "cerebellum_lab"


def _ns(t_s: float) -> int:
    """Simulated seconds → MCAP nanoseconds (uint64, so negative times are refused)."""
    t = float(t_s)
    if not math.isfinite(t) or t < 0:
        raise ValueError(f"simulated time must be finite and >= 0, got {t_s!r}")
    return int(round(t * 1e9))


def _stamp(ns: int) -> dict[str, int]:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _num(x: Any) -> float | None:
    """A finite float, or None (JSON null) for NaN/inf."""
    v = float(x)
    return v if math.isfinite(v) else None


def _vec(x: ArrayLike, what: str) -> list[float | None]:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise ValueError(f"{what} must be 1-D, got shape {a.shape}")
    return [v if math.isfinite(v) else None for v in a.tolist()]


def _value_kind(v: Any) -> str:
    """Kind (key of ``schemas.VALUE_KINDS``) of one ``values`` entry."""
    if isinstance(v, (bool, np.bool_)):
        return "boolean"
    if isinstance(v, (int, np.integer)):
        return "integer"
    if isinstance(v, (float, np.floating)):
        return "number"
    a = np.asarray(v)
    if a.ndim == 0:
        if a.dtype == bool:
            return "boolean"
        return "integer" if np.issubdtype(a.dtype, np.integer) else "number"
    if a.ndim == 1 and (np.issubdtype(a.dtype, np.number) or a.dtype == bool or a.size == 0):
        return "number_array"
    raise ValueError(f"values entries must be scalars or 1-D numeric sequences, got shape {a.shape}")


def _value_json(v: Any, kind: str) -> Any:
    if kind == "boolean":
        return bool(v)
    if kind == "integer":
        return int(v)
    if kind == "number":
        return _num(v)
    return _vec(v, "values entry")


class McapRecorder:
    """Write one run to an MCAP file (see module docstring for timing and flushing).

    Parameters
    ----------
    path:
        Output file; parent folders are created.
    flush_every_s:
        Close the current chunk and flush the file whenever simulated time has advanced this much
        (<= 0: after every message).
    metadata:
        Written as an MCAP metadata record named ``"run"`` (e.g. config name, seed).
    frame_id:
        ``frame_id`` of the ``foxglove.PoseInFrame`` position messages (the world frame).
    plane:
        Where 2-D points lie in that frame; None: (x, y) ↦ (x, y, 0).
    spikes:
        ``"json"`` (default), ``"compact"`` (protobuf) or ``"off"``: see :mod:`cerebellum_lab.recording.spikes`.
    live:
        A :class:`~cerebellum_lab.recording.live.LiveView`, or None: every channel and message is also sent to
        it, as written (the file is the same with and without it).
    """

    def __init__(
        self,
        path: str | Path,
        flush_every_s: float = 1.0,
        metadata: Mapping[str, Any] | None = None,
        frame_id: str = "world",
        plane: Plane | None = None,
        spikes: str = "json",
        live: Any = None,
    ) -> None:
        if spikes not in sp.SPIKE_MODES:
            raise ValueError(f"spikes must be one of {', '.join(sp.SPIKE_MODES)}, got {spikes!r}")
        self.plane = plane
        self._plane_meta = {"plane": plane.metadata()} if plane is not None else None
        self.spike_mode = spikes
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.flush_every_s = float(flush_every_s)
        self.frame_id = frame_id
        self._file: IO[bytes] = open(self.path, "wb")  # noqa: SIM115 (closed in close())
        try:
            self._writer = Writer(self._file, compression=CompressionType.ZSTD)
            self._writer.start(profile="", library=LIBRARY)
            if metadata:
                self._writer.add_metadata("run", {str(k): str(v) for k, v in metadata.items()})
            self._file.flush()
        except BaseException:
            self._file.close()
            raise
        self._schema_ids: dict[str, int] = {}
        self._channels: dict[str, tuple[int, str]] = {}  # topic -> (channel id, schema name)
        self._sequence: dict[int, int] = {}
        self._value_kinds: dict[str, dict[str, str]] = {}
        self._vector_dims: dict[str, int] = {}
        self._bitmap_shape: dict[str, tuple[int, int]] = {}  # compact spikes: (neurons, steps) per topic
        self._chunk_start_ns: int | None = None  # log time of the open chunk's first message
        self._closed = False
        self._live = live  # a recording.live.LiveView: every channel and message mirrored there as written
        self._live_channels: dict[int, Any] = {}

    # --- context manager ------------------------------------------------------------------------
    def __enter__(self) -> McapRecorder:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Finish the file (summary, indexes, footer) and close it. Safe to call twice."""
        if self._closed:
            return
        self._closed = True
        try:
            self._writer.finish()
            self._file.flush()
        finally:
            self._file.close()
            for live in self._live_channels.values():  # the viewer sees the topics go with the run
                live.close()
            self._live_channels.clear()

    # --- plumbing ---------------------------------------------------------------------------------
    def _channel(self, topic: str, schema: dict[str, Any], metadata: dict[str, str] | None = None) -> int:
        known = self._channels.get(topic)
        if known is not None and known[1] == schema["title"]:  # every message after a topic's first
            return known[0]
        data = json.dumps(schema, separators=(",", ":")).encode()
        return self._register(topic, schema["title"], sc.SCHEMA_ENCODING, data, sc.MESSAGE_ENCODING, metadata)

    def _register(self, topic: str, name: str, schema_encoding: str, schema_data: bytes, message_encoding: str,
                  metadata: dict[str, str] | None = None) -> int:
        """The channel of ``topic`` (registered with its schema on first use; a topic keeps its schema)."""
        known = self._channels.get(topic)
        if known is not None:
            if known[1] != name:
                raise ValueError(f"topic {topic!r} was first logged as {known[1]}, not {name}")
            return known[0]
        key = f"{schema_encoding}:{name}"
        schema_id = self._schema_ids.get(key)
        if schema_id is None:
            schema_id = self._writer.register_schema(name=name, encoding=schema_encoding, data=schema_data)
            self._schema_ids[key] = schema_id
        channel_id = self._writer.register_channel(
            topic=topic, message_encoding=message_encoding, schema_id=schema_id, metadata=metadata or {}
        )
        self._channels[topic] = (channel_id, name)
        self._sequence[channel_id] = 0
        if self._live is not None:
            self._live_channels[channel_id] = self._live.channel(topic, name, schema_encoding, schema_data,
                                                                 message_encoding, metadata)
        return channel_id

    def _write(self, channel_id: int, ns: int, msg: dict[str, Any]) -> None:
        self._write_bytes(channel_id, ns, json.dumps(msg, separators=(",", ":"), allow_nan=False).encode())

    def _write_bytes(self, channel_id: int, ns: int, data: bytes) -> None:
        if self._closed:
            raise RuntimeError(f"recorder for {self.path} is closed")
        # Close the open chunk *before* a message that lies flush_every_s past the chunk's first
        # message: every chunk then spans < flush_every_s of simulated time, which bounds the loss.
        if self._chunk_start_ns is not None and ns - self._chunk_start_ns >= self.flush_every_s * 1e9:
            self.flush()
        if self._chunk_start_ns is None:
            self._chunk_start_ns = ns
        seq = self._sequence[channel_id]
        self._sequence[channel_id] = seq + 1
        self._writer.add_message(channel_id=channel_id, log_time=ns, publish_time=ns, data=data, sequence=seq)
        if self._live_channels:  # only with a live view: a plain run's hot path stays as it was
            live = self._live_channels.get(channel_id)
            if live is not None:
                live.log(data, ns)
        if self.flush_every_s <= 0:
            self.flush()

    def flush(self) -> None:
        """Close the current chunk and push it to the OS now (called automatically, see class doc)."""
        if self._closed:
            return
        self._chunk_start_ns = None
        flush = getattr(self._writer, "flush", None)
        if flush is not None:  # mcap >= 1.6: finalises the open chunk and flushes the stream
            flush()
        else:  # older mcap: same effect through the (long-standing) private chunk finaliser
            self._writer._Writer__finalize_chunk()  # type: ignore[attr-defined]
        self._file.flush()

    # --- public logging API --------------------------------------------------------------------
    def joint_state(
        self,
        t_s: float,
        names: Sequence[str],
        position: ArrayLike,
        velocity: ArrayLike,
        effort: ArrayLike | None = None,
        topic: str = "/joint_states",
    ) -> None:
        """Joint positions [rad], velocities [rad/s] and optionally efforts, as ``foxglove.JointStates``."""
        ns = _ns(t_s)
        names = [str(n) for n in names]
        pos = _vec(position, "position")
        vel = _vec(velocity, "velocity")
        eff = _vec(effort, "effort") if effort is not None else None
        if not (len(names) == len(pos) == len(vel)) or (eff is not None and len(eff) != len(names)):
            raise ValueError("names, position, velocity (and effort) must have the same length")
        joints = []
        for i, n in enumerate(names):
            j: dict[str, Any] = {"name": n, "position": pos[i], "velocity": vel[i]}
            if eff is not None:
                j["effort"] = eff[i]
            joints.append(j)
        ch = self._channel(topic, sc.JOINT_STATES)
        self._write(ch, ns, {"timestamp": _stamp(ns), "joints": joints})

    def point(self, topic: str, t_s: float, xyz: ArrayLike) -> None:
        """A position [m] as ``foxglove.PoseInFrame`` with identity orientation: 3-D is a world point,
        2-D a plane point (mapped through ``plane``; without one it gets z = 0)."""
        ns = _ns(t_s)
        p = _vec(xyz, "xyz")
        if not 2 <= len(p) <= 3:
            raise ValueError(f"a point has 2 or 3 coordinates, got {len(p)}")
        if len(p) == 2:
            p = self.plane.to_world(p) if self.plane is not None else [*p, 0.0]  # type: ignore[arg-type]
        ch = self._channel(topic, sc.POSE_IN_FRAME, self._plane_meta)
        msg = {
            "timestamp": _stamp(ns),
            "frame_id": self.frame_id,
            "pose": {
                "position": {"x": p[0], "y": p[1], "z": p[2]},
                "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
            },
        }
        self._write(ch, ns, msg)

    def vector(self, topic: str, t_s: float, xyz: ArrayLike) -> None:
        """A velocity (or any vector). 1..3 components: ``foxglove.Vector3`` zero-padded to 3;
        more: ``cerebellum_lab.VectorN``. The logged length is kept in the channel metadata
        (``dim``) so the reader returns exactly the logged components as ``values``; it must not
        change within a topic."""
        ns = _ns(t_s)
        v = _vec(xyz, "vector")
        dim = self._vector_dims.setdefault(topic, len(v))
        if len(v) != dim:
            raise ValueError(f"topic {topic!r} carries {dim}-D vectors, got {len(v)}-D")
        if 1 <= dim <= 3:
            ch = self._channel(topic, sc.VECTOR3, {"dim": str(dim)})
            v = v + [0.0] * (3 - dim)
            self._write(ch, ns, {"x": v[0], "y": v[1], "z": v[2]})
        elif dim > 3:
            ch = self._channel(topic, sc.VECTOR_N, {"dim": str(dim)})
            self._write(ch, ns, {"timestamp": _stamp(ns), "values": v})
        else:
            raise ValueError("a vector needs at least one component")

    def plane_vector(self, topic: str, t_s: float, xy: ArrayLike) -> None:
        """A task-plane vector (a velocity in the camera's plane, m/s) as a world-frame ``foxglove.Vector3``:
        v_x·u + v_y·v through the recorder's ``plane`` (the UR3's plane is the world's x–z, so a plane y is a
        world z), as the poses are; the channel's ``plane`` metadata lets :func:`read_run` give the plane's
        two coordinates back as ``values``. Without a plane it is :meth:`vector` (z = 0)."""
        v = _vec(xy, "vector")
        if len(v) == 3:  # a spatial arm's task space is the world: its vectors are world vectors already
            self.vector(topic, t_s, v)
            return
        if len(v) != 2:
            raise ValueError(f"a task vector has 2 (plane) or 3 (world) components, got {len(v)}")
        if self.plane is None:
            self.vector(topic, t_s, v)
            return
        ns = _ns(t_s)
        self._vector_dims.setdefault(topic, 2)
        world = [v[0] * a + v[1] * b for a, b in zip(self.plane.u, self.plane.v, strict=True)]
        ch = self._channel(topic, sc.VECTOR3, {"dim": "2", **(self._plane_meta or {})})
        self._write(ch, ns, {"x": world[0], "y": world[1], "z": world[2]})

    def values(self, topic: str, t_s: float, values: Mapping[str, float | int | bool | Sequence[float]]) -> None:
        """Controller internals: a JSON schema is built from the keys and kinds on first use; later
        calls on the topic must give the same keys with the same kinds (scalar vs array)."""
        ns = _ns(t_s)
        if "timestamp" in values:
            raise ValueError("'timestamp' is reserved in values messages")
        kinds = {str(k): _value_kind(v) for k, v in values.items()}
        known = self._value_kinds.get(topic)
        if known is None:
            self._value_kinds[topic] = kinds
            ch = self._channel(topic, sc.values_schema(topic, kinds))
        else:
            if kinds != known:
                raise ValueError(f"values on {topic!r} must keep keys/kinds {known}, got {kinds}")
            ch = self._channels[topic][0]
        msg: dict[str, Any] = {"timestamp": _stamp(ns)}
        for k, v in values.items():
            msg[str(k)] = _value_json(v, kinds[str(k)])
        self._write(ch, ns, msg)

    def spikes(self, topic: str, t_s: float, steps: np.ndarray, neurons: np.ndarray, first_step: int = 0) -> None:
        """Spikes of one network iteration: step index within the iteration (0 = its first step), neuron
        index, and the network's absolute step at the iteration's first step. Written as JSON, compact
        protobuf or not at all, by the recorder's ``spikes`` mode."""
        ns = _ns(t_s)
        st = np.asarray(steps).astype(np.int64, copy=False).ravel()
        nr = np.asarray(neurons).astype(np.int64, copy=False).ravel()
        if st.shape != nr.shape:
            raise ValueError(f"steps and neurons differ in length: {st.size} vs {nr.size}")
        if (st.size and (st.min() < 0 or nr.min() < 0)) or int(first_step) < 0:
            raise ValueError("spike steps, neuron indices and the first step must be >= 0")
        if self.spike_mode == "off":
            return
        if self.spike_mode == "compact":  # the bitmap grows to the largest neuron and step seen on the topic
            rows, cols = self._bitmap_shape.get(topic, (0, 0))
            if st.size:
                rows, cols = max(rows, int(nr.max()) + 1), max(cols, int(st.max()) + 1)
            self._bitmap_shape[topic] = (rows, cols)
            ch = self._register(topic, sp.BITMAP_SCHEMA_NAME, sp.PROTOBUF, sp.DESCRIPTOR_SET, sp.PROTOBUF)
            self._write_bytes(ch, ns, sp.encode_compact(ns, int(first_step), st, nr, rows, cols))
            return
        ch = self._channel(topic, sc.SPIKE_RASTER)
        self._write(ch, ns, {"timestamp": _stamp(ns), "first_step": int(first_step), "steps": st.tolist(),
                             "neurons": nr.tolist()})

    def transforms(self, t_s: float, frames: Iterable[LinkFrame], topic: str = "/tf") -> None:
        """Link frames (parent, child, translation [m], quaternion x, y, z, w) as ``foxglove.FrameTransforms``.

        Nothing is written for no frames (a robot without a link chain)."""
        ns = _ns(t_s)
        msg = frame_transforms(_stamp(ns), frames)
        if msg["transforms"]:
            self._write(self._channel(topic, sc.FRAME_TRANSFORMS), ns, msg)

    def robot_description(self, urdf: str, name: str = "robot.urdf", t_s: float = 0.0,
                          topic: str = "/robot_description") -> None:
        """The robot's URDF: an MCAP attachment ``name`` (for tools) and a ``std_msgs/String`` message on
        ``topic``, the form Foxglove's 3D panel loads as a URDF layer."""
        ns = _ns(t_s)
        if self._closed:
            raise RuntimeError(f"recorder for {self.path} is closed")
        self._writer.add_attachment(create_time=0, log_time=ns, name=name, media_type="application/xml",
                                    data=urdf.encode())
        self._write(self._channel(topic, sc.ROBOT_DESCRIPTION), ns, {"data": urdf})

    def camera_calibration(self, topic: str, t_s: float, frame_id: str, width: int, height: int, K: ArrayLike,
                           P: ArrayLike) -> None:
        """A pinhole camera as ``foxglove.CameraCalibration``: no distortion (``plumb_bob`` with D = 0), the
        rectification R the identity, ``K`` (3 × 3) and ``P`` (3 × 4) row-major."""
        k, p = np.asarray(K, dtype=float).reshape(9), np.asarray(P, dtype=float).reshape(12)
        ns = _ns(t_s)
        ch = self._channel(topic, sc.CAMERA_CALIBRATION)
        self._write(ch, ns, {"timestamp": _stamp(ns), "frame_id": frame_id, "width": int(width),
                             "height": int(height), "distortion_model": "plumb_bob", "D": [0.0] * 5,
                             "K": k.tolist(), "R": np.eye(3).reshape(9).tolist(), "P": p.tolist()})

    def image_point(self, topic: str, t_s: float, uv: ArrayLike, diameter_px: float = 12.0) -> None:
        """A detected point (u, v) in pixels as ``foxglove.ImageAnnotations``: one circle (the marker's centroid)."""
        u, v = (float(c) for c in np.asarray(uv, dtype=float).reshape(2))
        ns = _ns(t_s)
        ch = self._channel(topic, sc.IMAGE_ANNOTATIONS)
        green = {"r": 0.1, "g": 0.8, "b": 0.2, "a": 1.0}
        circle = {"timestamp": _stamp(ns), "position": {"x": u, "y": v}, "diameter": float(diameter_px),
                  "thickness": 2.0, "fill_color": {**green, "a": 0.0}, "outline_color": green, "metadata": []}
        self._write(ch, ns, {"timestamp": _stamp(ns), "circles": [circle], "points": [], "texts": [], "metadata": []})

    def event(self, t_s: float, text: str, level: str = "info", topic: str = "/events") -> None:
        """A text event (e.g. ``"reach 3 end"``) as ``foxglove.Log``; level is one of
        unknown/debug/info/warning/error/fatal."""
        ns = _ns(t_s)
        lv = level.lower()
        lv = sc.LOG_LEVEL_ALIASES.get(lv, lv)
        if lv not in sc.LOG_LEVELS:
            raise ValueError(f"unknown log level {level!r}; use one of {sorted(sc.LOG_LEVELS)}")
        ch = self._channel(topic, sc.LOG)
        msg = {
            "timestamp": _stamp(ns),
            "level": sc.LOG_LEVELS[lv],
            "message": str(text),
            "name": LIBRARY,
            "file": "",
            "line": 0,
        }
        self._write(ch, ns, msg)


__all__ = ["McapRecorder"]
