"""How spike rasters are written: ``recording.spikes = json | compact | off``.

Why a compact mode: a radial run with the cerebellum logs one DCN raster per control period (~240
spikes each, 16 500 periods); as JSON (``cerebellum_lab.SpikeRaster``) that is the largest part of
the log. ``compact`` writes each raster as a **bitmap** in a protobuf message whose
``FileDescriptorSet`` is the channel's schema, so any protobuf tool (and Foxglove's Raw Messages
panel) decodes it without our code; ``read_run`` turns it back into exactly the JSON arrays. Measured
on a short dm_cb run after MCAP's zstd chunk compression: JSON 71 kB, packed step/neuron varints
57 kB, step-delta varints 47 kB, this bitmap 25 kB (a DCN neuron fires tonically, so its row of
steps repeats). The price: Foxglove cannot plot a bitmap as a raster (``neurons[:]`` exists only in
the JSON form), hence JSON stays the default. The message, in protobuf terms::

    syntax = "proto3";
    package cerebellum_lab;
    import "google/protobuf/timestamp.proto";
    message SpikeBitmap {
      google.protobuf.Timestamp timestamp = 1;  // simulated time of the iteration's first step
      uint64 first_step = 2;   // the network's absolute step at that first step
      uint32 n_neurons = 3;    // rows: neurons 0 … n_neurons − 1
      uint32 n_steps = 4;      // columns: steps 0 … n_steps − 1 of the iteration
      bytes raster = 5;        // n_neurons × n_steps bits, row-major (neuron, then step), each byte's
                               // most significant bit first (numpy.packbits); bit set = a spike
    }

A topic's bitmap is as large as the largest neuron and step index seen so far on it, so that
consecutive rasters line up for the compressor. A bitmap holds a *set*: the recorder refuses a
neuron twice at one step, and spikes read back ordered by step, then neuron (the engine's order).
``off`` writes no spikes (the figures and the paper's DCN rasters then have none).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import protowire as pw

#: The values of ``recording.spikes``.
SPIKE_MODES: tuple[str, ...] = ("json", "compact", "off")
BITMAP_SCHEMA_NAME = "cerebellum_lab.SpikeBitmap"
PROTOBUF = "protobuf"

_OPTIONAL = 1
_INT64, _INT32, _UINT64, _UINT32, _MESSAGE, _BYTES = 3, 5, 4, 13, 11, 12


def _field(name: str, number: int, kind: int, type_name: str = "") -> bytes:
    """An optional FieldDescriptorProto (name 1, number 3, label 4, type 5, type_name 6)."""
    body = pw.field_string(1, name) + pw.field_varint(3, number) + pw.field_varint(4, _OPTIONAL)
    body += pw.field_varint(5, kind)
    if type_name:
        body += pw.field_string(6, type_name)
    return pw.field_bytes(2, body)


def _file(name: str, package: str, message: str, fields: bytes, dependency: str = "") -> bytes:
    """A FileDescriptorProto with one message (name 1, package 2, dependency 3, message_type 4, syntax 12)."""
    body = pw.field_string(1, name) + pw.field_string(2, package)
    if dependency:
        body += pw.field_string(3, dependency)
    body += pw.field_bytes(4, pw.field_string(1, message) + fields)
    body += pw.field_string(12, "proto3")
    return pw.field_bytes(1, body)  # FileDescriptorSet.file


#: The channel's schema: a FileDescriptorSet with google/protobuf/timestamp.proto and the bitmap.
DESCRIPTOR_SET: bytes = _file(
    "google/protobuf/timestamp.proto", "google.protobuf", "Timestamp",
    _field("seconds", 1, _INT64) + _field("nanos", 2, _INT32),
) + _file(
    "cerebellum_lab/SpikeBitmap.proto", "cerebellum_lab", "SpikeBitmap",
    _field("timestamp", 1, _MESSAGE, ".google.protobuf.Timestamp") + _field("first_step", 2, _UINT64)
    + _field("n_neurons", 3, _UINT32) + _field("n_steps", 4, _UINT32) + _field("raster", 5, _BYTES),
    dependency="google/protobuf/timestamp.proto",
)


def bitmap(steps: np.ndarray, neurons: np.ndarray, n_neurons: int, n_steps: int) -> bytes:
    """The packed neuron × step bitmap; refuses a neuron that fires twice in one step (not a set)."""
    grid = np.zeros((n_neurons, n_steps), dtype=bool)
    grid[neurons, steps] = True
    if int(grid.sum()) != steps.size:
        raise ValueError("a compact spike raster cannot hold a neuron twice at one step")
    return np.packbits(grid).tobytes()


def encode_compact(ns: int, first_step: int, steps: np.ndarray, neurons: np.ndarray,
                   n_neurons: int, n_steps: int) -> bytes:
    """One protobuf SpikeBitmap (fields at their proto3 defaults are left out, as protobuf does)."""
    sec, nsec = divmod(int(ns), 1_000_000_000)
    stamp = (pw.field_varint(1, sec) if sec else b"") + (pw.field_varint(2, nsec) if nsec else b"")
    out = pw.field_bytes(1, stamp)
    for number, value in ((2, first_step), (3, n_neurons), (4, n_steps)):
        if value:
            out += pw.field_varint(number, int(value))
    if steps.size:
        out += pw.field_bytes(5, bitmap(steps, neurons, n_neurons, n_steps))
    return out


def decode_compact(data: bytes) -> dict[str, Any]:
    """A protobuf SpikeBitmap as the JSON message's fields: first_step, and steps and neurons (int64
    arrays, ordered by step, then neuron)."""
    values: dict[int, Any] = {2: 0, 3: 0, 4: 0, 5: b""}
    for number, _, value in pw.fields(data):
        if number in values:
            values[number] = value
    n_neurons, n_steps, raw = int(values[3]), int(values[4]), values[5]
    if raw and len(raw) != -(-n_neurons * n_steps // 8):  # a bitmap is exactly its declared bits, packed
        raise ValueError(f"a compact spike raster declares {n_neurons} neurons × {n_steps} steps "
                         f"({-(-n_neurons * n_steps // 8)} bytes) but holds {len(raw)} bytes")
    bits = np.unpackbits(np.frombuffer(raw, dtype=np.uint8), count=n_neurons * n_steps) if raw else np.zeros(0, bool)
    grid = bits.reshape(n_neurons, n_steps) if raw else np.zeros((0, 0), bool)
    steps, neurons = np.nonzero(grid.T)  # step-major: ordered by step, then neuron
    return {"first_step": int(values[2]), "steps": steps.astype(np.int64), "neurons": neurons.astype(np.int64)}


__all__ = ["BITMAP_SCHEMA_NAME", "DESCRIPTOR_SET", "PROTOBUF", "SPIKE_MODES", "bitmap", "decode_compact",
           "encode_compact"]
