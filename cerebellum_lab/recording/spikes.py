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
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory, timestamp_pb2

#: The values of ``recording.spikes``.
SPIKE_MODES: tuple[str, ...] = ("json", "compact", "off")
BITMAP_SCHEMA_NAME = "cerebellum_lab.SpikeBitmap"
PROTOBUF = "protobuf"


def _bitmap_file() -> descriptor_pb2.FileDescriptorProto:
    """``cerebellum_lab/SpikeBitmap.proto`` (the message in the module doc), as protobuf's own descriptor."""
    F = descriptor_pb2.FieldDescriptorProto
    file = descriptor_pb2.FileDescriptorProto(name="cerebellum_lab/SpikeBitmap.proto", package="cerebellum_lab",
                                              syntax="proto3", dependency=["google/protobuf/timestamp.proto"])
    message = file.message_type.add(name="SpikeBitmap")
    message.field.add(name="timestamp", number=1, label=F.LABEL_OPTIONAL, type=F.TYPE_MESSAGE,
                      type_name=".google.protobuf.Timestamp")
    for name, number, kind in (("first_step", 2, F.TYPE_UINT64), ("n_neurons", 3, F.TYPE_UINT32),
                               ("n_steps", 4, F.TYPE_UINT32), ("raster", 5, F.TYPE_BYTES)):
        message.field.add(name=name, number=number, label=F.LABEL_OPTIONAL, type=kind)
    return file


def _timestamp_file() -> descriptor_pb2.FileDescriptorProto:
    file = descriptor_pb2.FileDescriptorProto()
    timestamp_pb2.DESCRIPTOR.CopyToProto(file)
    return file


#: The channel's schema: a FileDescriptorSet with google/protobuf/timestamp.proto and the bitmap.
DESCRIPTOR_SET: bytes = descriptor_pb2.FileDescriptorSet(file=[_timestamp_file(), _bitmap_file()]).SerializeToString(
    deterministic=True)


def _message_class() -> Any:
    pool = descriptor_pool.DescriptorPool()
    for file in descriptor_pb2.FileDescriptorSet.FromString(DESCRIPTOR_SET).file:
        pool.Add(file)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(BITMAP_SCHEMA_NAME))


#: The SpikeBitmap message class, built by protobuf from :data:`DESCRIPTOR_SET`.
SpikeBitmap = _message_class()


def bitmap(steps: np.ndarray, neurons: np.ndarray, n_neurons: int, n_steps: int) -> bytes:
    """The packed neuron × step bitmap; refuses a neuron that fires twice in one step (not a set)."""
    grid = np.zeros((n_neurons, n_steps), dtype=bool)
    grid[neurons, steps] = True
    if int(grid.sum()) != steps.size:
        raise ValueError("a compact spike raster cannot hold a neuron twice at one step")
    return np.packbits(grid).tobytes()


def encode_compact(ns: int, first_step: int, steps: np.ndarray, neurons: np.ndarray,
                   n_neurons: int, n_steps: int) -> bytes:
    """One SpikeBitmap, serialised by protobuf (deterministically: the same raster gives the same bytes)."""
    message = SpikeBitmap(first_step=int(first_step), n_neurons=int(n_neurons), n_steps=int(n_steps))
    message.timestamp.SetInParent()
    message.timestamp.seconds, message.timestamp.nanos = divmod(int(ns), 1_000_000_000)
    if steps.size:
        message.raster = bitmap(steps, neurons, n_neurons, n_steps)
    return message.SerializeToString(deterministic=True)


def spikes_of(message: Any) -> dict[str, Any]:
    """A decoded SpikeBitmap (any protobuf message with its fields: ``mcap-protobuf-support``'s decoder
    makes it from the channel's schema) as the JSON message's fields: first_step, and steps and neurons (int64
    arrays, ordered by step, then neuron). A raster whose declared size is not its bytes is refused before
    anything is allocated (a 3-kB log must not ask for gigabytes)."""
    n_neurons, n_steps, raw = int(message.n_neurons), int(message.n_steps), bytes(message.raster)
    if raw and len(raw) != -(-n_neurons * n_steps // 8):  # a bitmap is exactly its declared bits, packed
        raise ValueError(f"a compact spike raster declares {n_neurons} neurons × {n_steps} steps "
                         f"({-(-n_neurons * n_steps // 8)} bytes) but holds {len(raw)} bytes")
    bits = np.unpackbits(np.frombuffer(raw, dtype=np.uint8), count=n_neurons * n_steps) if raw else np.zeros(0, bool)
    grid = bits.reshape(n_neurons, n_steps) if raw else np.zeros((0, 0), bool)
    steps, neurons = np.nonzero(grid.T)  # step-major: ordered by step, then neuron
    return {"first_step": int(message.first_step), "steps": steps.astype(np.int64),
            "neurons": neurons.astype(np.int64)}


def decode_compact(data: bytes) -> dict[str, Any]:
    """One serialised SpikeBitmap, decoded by protobuf with this module's class (:func:`spikes_of`)."""
    return spikes_of(SpikeBitmap.FromString(data))


__all__ = ["BITMAP_SCHEMA_NAME", "DESCRIPTOR_SET", "PROTOBUF", "SPIKE_MODES", "SpikeBitmap", "bitmap",
           "decode_compact", "encode_compact", "spikes_of"]
