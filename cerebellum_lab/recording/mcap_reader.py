"""Read a recorded run back into numpy arrays, also from a run that was killed mid-way.

:func:`read_run` returns ``{topic: {"t": float64 [K] seconds, field: array [K, ...], ...}}`` with
messages in the order they were written. Per schema (see :mod:`cerebellum_lab.recording.schemas`):

=============================  ================================================================
schema                          fields besides ``t``
=============================  ================================================================
``foxglove.PoseInFrame``        ``xyz`` [K, 3] (world), ``quat`` [K, 4] (x, y, z, w), ``frame_id`` [K] str,
                                ``xy`` [K, 2] plane coordinates (through the channel's ``plane``
                                metadata; logs without one: ``xyz[:, :2]``)
``foxglove.FrameTransforms``    ``parent``/``child`` [K, n] str, ``translation`` [K, n, 3],
                                ``rotation`` [K, n, 4] (x, y, z, w); n transforms per message (a
                                topic whose messages differ in n: flattened as a foreign one)
``foxglove.Vector3``            ``xyz`` [K, 3]; ``values`` [K, dim] = exactly the logged components
``cerebellum_lab.VectorN``      ``values`` [K, dim]
``foxglove.JointStates``        ``name`` [K, n] str, ``position``/``velocity`` [K, n],
                                ``effort`` [K, n] (only if any message had efforts; NaN elsewhere)
``foxglove.Log``                ``text`` [K] str, ``level`` [K] int (Foxglove LogLevel), ``name``
``cerebellum_lab.SpikeRaster``  ragged, so *not* [K, ...]: ``count`` [K] spikes per message,
                                ``first_step`` [K] (0 in logs written before it existed), and per
                                spike ``steps``, ``neurons``, ``message`` (index into ``t``) [S]
``cerebellum_lab.SpikeBitmap``  (``spikes="compact"``, protobuf) the same arrays as SpikeRaster
``cerebellum_lab.values.*``     one array per key: [K] (float64 / int64 / bool) or [K, n] float64
other (foreign files)           nested keys flattened with dots, stacked where possible
=============================  ================================================================

Channels of another message encoding (foreign files) give their raw ``data`` [K] (bytes objects).
:func:`read_attachments` returns the file's attachments (the recorder's URDF).

Times are MCAP log times: integer nanoseconds divided by 1e9. JSON ``null`` (a non-finite value
at writing) reads as NaN.

Complete files are read through mcap's indexed reader (``make_reader`` → summary and chunk
indexes). A file without a valid footer/summary (the process was killed) is read with mcap's
``StreamReader`` with CRC checks on: records are taken in file order until the first incomplete
or corrupt one, so everything in completely written chunks is returned and nothing after.
"""

from __future__ import annotations

import contextlib
import json
import math
import struct
from collections import defaultdict
from collections.abc import Collection, Iterable
from pathlib import Path
from typing import Any

import numpy as np
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Attachment, Channel, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from . import schemas as sc
from . import spikes as sp
from .frames import Plane

try:
    from zstandard import ZstdError as _ZstdError
except ImportError:  # pragma: no cover - zstandard ships with mcap's writer default
    _ZstdError = McapError

#: What a cut-off record raises inside mcap's stream reader (short read → struct/EndOfFile,
#: cut chunk → zstd error or CRC mismatch (a ValueError)).
_TRUNCATION_ERRORS: tuple[type[BaseException], ...] = (
    McapError,
    struct.error,
    ValueError,
    EOFError,
    _ZstdError,
)

_Item = tuple[Schema | None, Channel, Message]


_MAGIC = b"\x89MCAP0\r\n"


def _ends_with_magic(f: Any) -> bool:
    f.seek(0, 2)
    if f.tell() < 2 * len(_MAGIC):
        return False
    f.seek(-len(_MAGIC), 2)
    return f.read(len(_MAGIC)) == _MAGIC


#: Which messages to read: all (None), or those of the first or the last so many seconds of the messages
#: read (``("first", s)``, ``("last", s)``), both ends inclusive.
Window = tuple[str, float] | None


def _take_window(ordered: Iterable[_Item], seconds: float) -> list[_Item]:
    """The items of ``ordered`` (in time order from one end of the log) until one lies more than ``seconds``
    from the first: what a window reads, stopping there (the index then decompresses no further chunk)."""
    span = int(round(seconds * 1e9))
    items: list[_Item] = []
    for item in ordered:
        if items and abs(item[2].log_time - items[0][2].log_time) > span:
            break
        items.append(item)
    return items


def _read_indexed(f: Any, topics: Collection[str] | None = None,
                  window: Window = None) -> tuple[list[_Item], dict[str, dict[str, str]]] | None:
    """All messages (of ``topics``; None: every topic; of ``window``) through the summary/chunk index, or
    None when the file is not complete."""
    if not _ends_with_magic(f):  # a cut file: do not let the indexed reader parse garbage as a footer
        return None
    try:
        f.seek(0)
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        if summary is None or not summary.chunk_indexes:
            return None
        chosen = None if topics is None else list(topics)
        if window is None:
            items = list(reader.iter_messages(topics=chosen, log_time_order=False))
        else:  # read from that end on (ties in file order once turned back)
            end, seconds = window
            items = _take_window(reader.iter_messages(topics=chosen, log_time_order=True, reverse=end == "last"),
                                 seconds)
            items = items[::-1] if end == "last" else items
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    except _TRUNCATION_ERRORS:
        return None
    return items, meta


def _read_stream(f: Any, topics: Collection[str] | None = None) -> tuple[list[_Item], dict[str, dict[str, str]], bool]:
    """Linear scan; returns (messages of ``topics``, metadata, complete) and stops at the first broken record."""
    f.seek(0)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    items: list[_Item] = []
    meta: dict[str, dict[str, str]] = {}
    complete = False
    try:
        for rec in StreamReader(f, validate_crcs=True).records:
            if isinstance(rec, Schema):
                schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                channels[rec.id] = rec
            elif isinstance(rec, Message):
                ch = channels.get(rec.channel_id)
                if ch is None or (topics is not None and ch.topic not in topics):  # no channel: not in a valid file
                    continue
                items.append((schemas.get(ch.schema_id), ch, rec))
            elif isinstance(rec, Metadata):
                meta[rec.name] = dict(rec.metadata)
            elif isinstance(rec, Footer):
                complete = True
    except _TRUNCATION_ERRORS:
        pass
    return items, meta, complete


def _read_items(path: str | Path, topics: Collection[str] | None = None,
                window: Window = None) -> tuple[list[_Item], dict[str, dict[str, str]]]:
    with open(path, "rb") as f:
        head = f.read(len(_MAGIC))
        if len(head) == len(_MAGIC) and head != _MAGIC:  # shorter: killed before the header was out
            raise ValueError(f"{path} is not an MCAP file")
        got = _read_indexed(f, topics, window)
        if got is not None:
            return got
        items, meta, _ = _read_stream(f, topics)
        if window is not None:  # a cut log has no index: all of it, then the window, as the index reads it
            end, seconds = window
            ordered = sorted(items, key=lambda item: item[2].log_time)
            items = _take_window(reversed(ordered), seconds)[::-1] if end == "last" else _take_window(ordered, seconds)
        return items, meta


# --- decoding ---------------------------------------------------------------------------------


def _floats(rows: list[Any]) -> np.ndarray:
    """Stack numbers (None → NaN) into float64; ragged rows become an object array of arrays."""
    try:
        return np.array(rows, dtype=np.float64)
    except ValueError:
        out = np.empty(len(rows), dtype=object)
        for i, r in enumerate(rows):
            out[i] = np.array(r, dtype=np.float64)
        return out


def _strings(rows: list[Any]) -> np.ndarray:
    return np.array(rows, dtype=str) if rows else np.array([], dtype=str)


def _decode_pose(msgs: list[dict[str, Any]], channel: Channel) -> dict[str, np.ndarray]:
    pos = [[m["pose"]["position"][k] for k in "xyz"] for m in msgs]
    quat = [[m["pose"]["orientation"][k] for k in "xyzw"] for m in msgs]
    xyz = _floats(pos).reshape(-1, 3)
    plane = channel.metadata.get("plane")
    return {
        "xyz": xyz,
        "xy": Plane.from_metadata(plane).to_plane(xyz) if plane else xyz[:, :2].copy(),
        "quat": _floats(quat).reshape(-1, 4),
        "frame_id": _strings([m.get("frame_id", "") for m in msgs]),
    }


def _decode_transforms(msgs: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    tfs = [m["transforms"] for m in msgs]
    return {
        "parent": _strings([[f["parent_frame_id"] for f in ts] for ts in tfs]),
        "child": _strings([[f["child_frame_id"] for f in ts] for ts in tfs]),
        "translation": _floats([[[f["translation"][k] for k in "xyz"] for f in ts] for ts in tfs]),
        "rotation": _floats([[[f["rotation"][k] for k in "xyzw"] for f in ts] for ts in tfs]),
    }


def _decode_vector3(msgs: list[dict[str, Any]], channel: Channel) -> dict[str, np.ndarray]:
    xyz = _floats([[m[k] for k in "xyz"] for m in msgs]).reshape(-1, 3)
    dim = int(channel.metadata.get("dim", 3))
    plane = channel.metadata.get("plane")
    if plane and dim == 2:  # a task-plane vector written in the world frame: its plane components
        p = Plane.from_metadata(plane)
        return {"xyz": xyz, "values": np.c_[xyz @ np.asarray(p.u), xyz @ np.asarray(p.v)]}
    return {"xyz": xyz, "values": xyz[:, :dim].copy()}


def _decode_vector_n(msgs: list[dict[str, Any]], channel: Channel) -> dict[str, np.ndarray]:
    vals = _floats([m["values"] for m in msgs])
    if vals.dtype != object and vals.ndim == 1:  # zero messages
        vals = vals.reshape(0, int(channel.metadata.get("dim", 0)))
    return {"values": vals}


def _decode_joints(msgs: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    out = {
        "name": _strings([[j["name"] for j in m["joints"]] for m in msgs]),
        "position": _floats([[j.get("position") for j in m["joints"]] for m in msgs]),
        "velocity": _floats([[j.get("velocity") for j in m["joints"]] for m in msgs]),
    }
    if any("effort" in j for m in msgs for j in m["joints"]):
        out["effort"] = _floats([[j.get("effort") for j in m["joints"]] for m in msgs])
    return out


def _decode_log(msgs: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    return {
        "text": _strings([m.get("message", "") for m in msgs]),
        "level": np.array([int(m.get("level", 0)) for m in msgs], dtype=np.int64),
        "name": _strings([m.get("name", "") for m in msgs]),
    }


def _decode_spikes(msgs: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    count = np.array([len(m["steps"]) for m in msgs], dtype=np.int64)
    cat = (lambda key: np.concatenate([np.asarray(m[key], dtype=np.int64) for m in msgs])) if msgs else None
    return {
        "count": count,
        "first_step": np.array([int(m.get("first_step", 0)) for m in msgs], dtype=np.int64),
        "steps": cat("steps") if cat else np.zeros(0, np.int64),
        "neurons": cat("neurons") if cat else np.zeros(0, np.int64),
        "message": np.repeat(np.arange(len(msgs), dtype=np.int64), count),
    }


def _decode_values(msgs: list[dict[str, Any]], schema: dict[str, Any]) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for key, prop in schema.get("properties", {}).items():
        if key == "timestamp":
            continue
        rows = [m.get(key) for m in msgs]
        kind = prop.get("type")
        if kind == "integer":
            out[key] = np.array(rows, dtype=np.int64)
        elif kind == "boolean":
            out[key] = np.array(rows, dtype=bool)
        else:
            out[key] = _floats(rows)
    return out


def _flatten(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            flat.update(_flatten(v, key + "."))
        else:
            flat[key] = v
    return flat


def _decode_generic(msgs: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    flat = [_flatten(m) for m in msgs]
    keys: list[str] = []
    for f in flat:
        keys.extend(k for k in f if k not in keys)
    out: dict[str, np.ndarray] = {}
    for key in keys:
        rows = [f.get(key) for f in flat]
        try:
            arr = np.array(rows)
        except ValueError:
            arr = np.empty(len(rows), dtype=object)
            arr[:] = rows
        if arr.dtype == object:
            with contextlib.suppress(TypeError, ValueError):
                arr = np.array(rows, dtype=np.float64)
        out[key] = arr
    return out


def _decode_topic(schema: Schema | None, channel: Channel, msgs: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    name = schema.name if schema is not None else ""
    if name == sc.POSE_IN_FRAME["title"]:
        return _decode_pose(msgs, channel)
    if name == sc.FRAME_TRANSFORMS["title"] and len({len(m["transforms"]) for m in msgs}) <= 1:
        return _decode_transforms(msgs)
    if name == sc.VECTOR3["title"]:
        return _decode_vector3(msgs, channel)
    if name == sc.VECTOR_N["title"]:
        return _decode_vector_n(msgs, channel)
    if name == sc.JOINT_STATES["title"]:
        return _decode_joints(msgs)
    if name == sc.LOG["title"]:
        return _decode_log(msgs)
    if name == sc.SPIKE_RASTER["title"]:
        return _decode_spikes(msgs)
    if name.startswith(sc.VALUES_PREFIX) and schema is not None:
        return _decode_values(msgs, json.loads(schema.data))
    return _decode_generic(msgs)


def _group(items: Iterable[_Item]) -> dict[str, dict[str, np.ndarray]]:
    from google.protobuf.message import DecodeError
    from mcap_protobuf.decoder import DecoderFactory

    protobuf = DecoderFactory()  # mcap-protobuf-support: message classes from each schema's FileDescriptorSet
    by_topic: dict[str, list[_Item]] = defaultdict(list)
    for item in items:
        by_topic[item[1].topic].append(item)
    run: dict[str, dict[str, np.ndarray]] = {}
    for topic, group in by_topic.items():
        schema, channel, _ = group[0]
        fields = {"t": np.array([m.log_time for _, _, m in group], dtype=np.int64) / 1e9}
        if channel.message_encoding == sc.MESSAGE_ENCODING:
            fields.update(_decode_topic(schema, channel, [json.loads(m.data) for _, _, m in group]))
        elif channel.message_encoding == sp.PROTOBUF and schema is not None and schema.name == sp.BITMAP_SCHEMA_NAME:
            try:  # the channel's own descriptor, through mcap-protobuf-support
                decode = protobuf.decoder_for(channel.message_encoding, schema)
                rasters = [sp.spikes_of(decode(m.data)) for _, _, m in group]
            except (McapError, DecodeError, TypeError, AttributeError) as error:  # AttributeError: a field missing
                raise ValueError(f"{topic}: its compact spike rasters cannot be decoded as {schema.name} "
                                 f"({type(error).__name__}: {error})") from None
            fields.update(_decode_spikes(rasters))
        else:  # an encoding this reader does not decode: the raw bytes
            data = np.empty(len(group), dtype=object)
            data[:] = [bytes(m.data) for _, _, m in group]
            fields["data"] = data
        run[topic] = fields
    return run


def read_run(path: str | Path, topics: Collection[str] | None = None,
             window: Window = None) -> dict[str, dict[str, np.ndarray]]:
    """Load every topic of a run log (complete or truncated), or only ``topics``, into numpy arrays (see
    module doc). A figure needs one or two topics of a log that holds a dozen: reading only those skips
    decoding the rest (a with-CB run's DCN rasters are most of its log). ``window`` ``("first", s)`` or
    ``("last", s)``: only the messages (of ``topics``, together) within ``s`` seconds of the first or the
    last of them, both ends inclusive (a complete log reads only the chunks that hold them)."""
    if isinstance(topics, str):  # one topic: not its characters
        topics = (topics,)
    items, _ = _read_items(path, topics, _checked_window(window))
    return _group(items)


def _checked_window(window: Any) -> Window:
    """``window`` as ``(end, seconds)`` with a finite number of seconds ≥ 0, or a ValueError naming it."""
    if window is None:
        return None
    try:
        end, seconds = window
        seconds = float(seconds)
    except (TypeError, ValueError):
        end, seconds = None, math.nan
    if end not in ("first", "last") or not (math.isfinite(seconds) and seconds >= 0):
        raise ValueError(f"window must be ('first' or 'last', a finite number of seconds ≥ 0), got {window!r}")
    return end, seconds


def read_metadata(path: str | Path) -> dict[str, dict[str, str]]:
    """The MCAP metadata records of a run log, by name (the recorder writes ``"run"``)."""
    _, meta = _read_items(path)
    return meta


def read_attachments(path: str | Path) -> dict[str, bytes]:
    """The attachments of a run log by name (the recorder attaches the robot's URDF), complete or cut."""
    out: dict[str, bytes] = {}
    with open(path, "rb") as f:
        if _ends_with_magic(f):  # complete: the summary's attachment index, no chunk decompressed
            with contextlib.suppress(*_TRUNCATION_ERRORS):
                f.seek(0)
                return {a.name: bytes(a.data) for a in make_reader(f, validate_crcs=True).iter_attachments()}
        f.seek(0)
        try:
            for rec in StreamReader(f, validate_crcs=True).records:
                if isinstance(rec, Attachment):
                    out[rec.name] = bytes(rec.data)
        except _TRUNCATION_ERRORS:
            pass
    return out


def is_complete(path: str | Path) -> bool:
    """True when the file has its summary and footer (the recorder was closed normally)."""
    with open(path, "rb") as f:
        if _read_indexed(f) is not None:
            return True
        return _read_stream(f)[2]


__all__ = ["is_complete", "read_attachments", "read_metadata", "read_run"]
