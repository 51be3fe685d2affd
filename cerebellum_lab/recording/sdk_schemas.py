"""Foxglove's JSON Schemas, generated from the foxglove SDK's own message definitions.

Why generated: the foxglove SDK (``foxglove-sdk`` on PyPI) writes its well-known messages as
protobuf and exposes their definitions only as protobuf ``FileDescriptorSet`` bytes
(``foxglove.messages.FrameTransforms.get_schema()``: name ``foxglove.FrameTransforms``, encoding
``protobuf``); it ships no JSON Schema text. The recorder writes JSON (our reader, ``mcap cat``, jq
and the notebooks read it), so the JSON Schema of each Foxglove type is derived here from the SDK's
descriptor with the rules of Foxglove's own generator (foxglove-sdk ``generateJsonSchema``):

=========================================  ==================================================
protobuf                                   JSON Schema
=========================================  ==================================================
double, float                              ``{"type": "number"}``
uint32/uint64/fixed32/fixed64              ``{"type": "integer", "minimum": 0}``
other integers                             ``{"type": "integer"}``
bool / string                              ``boolean`` / ``string``
bytes                                      ``{"type": "string", "contentEncoding": "base64"}``
google.protobuf.Timestamp                  ``time``: ``{sec >= 0, 0 <= nsec <= 999999999}``
google.protobuf.Duration                   ``duration``: ``{sec, 0 <= nsec <= 999999999}``
enum ``foxglove.Log.Level``                ``{"title": "foxglove.LogLevel", "oneOf": [{title, const}]}``
message ``foxglove.Vector3``               nested object titled ``foxglove.Vector3``
repeated                                   ``{"type": "array", "items": ...}``
=========================================  ==================================================

Every field is ``required`` except proto3 ``optional`` ones (e.g. JointState's position): the
required lists of Foxglove's published schemas. Descriptions are not in the SDK's descriptors, so
the generated schemas have none (Foxglove uses the schema *name* to pick a panel and the
properties for message-path completion, not the descriptions). Fixed-length arrays (``minItems``)
are not in protobuf either; none of the types the recorder writes has one.
"""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass, field
from importlib.metadata import version
from typing import Any

from google.protobuf import descriptor_pb2

_T = descriptor_pb2.FieldDescriptorProto
_UNSIGNED = {_T.TYPE_UINT64, _T.TYPE_FIXED64, _T.TYPE_FIXED32, _T.TYPE_UINT32}
_SIGNED = {_T.TYPE_INT64, _T.TYPE_INT32, _T.TYPE_SFIXED32, _T.TYPE_SFIXED64, _T.TYPE_SINT32, _T.TYPE_SINT64}

_TIME = {
    "type": "object",
    "title": "time",
    "properties": {
        "sec": {"type": "integer", "minimum": 0},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
    },
}
_DURATION = {
    "type": "object",
    "title": "duration",
    "properties": {
        "sec": {"type": "integer"},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
    },
}
_WELL_KNOWN = {".google.protobuf.Timestamp": _TIME, ".google.protobuf.Duration": _DURATION}


@dataclass
class _Message:
    title: str
    fields: list[descriptor_pb2.FieldDescriptorProto] = field(default_factory=list)


class _Registry:
    """Messages and enums of a FileDescriptorSet (read by protobuf's own ``descriptor_pb2``), by full name
    (``.foxglove.Log.Level``)."""

    def __init__(self, descriptor_set: bytes) -> None:
        self.messages: dict[str, _Message] = {}
        self.enums: dict[str, tuple[str, list[tuple[str, int]]]] = {}
        for file in descriptor_pb2.FileDescriptorSet.FromString(descriptor_set).file:
            for message in file.message_type:
                self._message(message, f".{file.package}", file.package, ())
            for enum in file.enum_type:
                self._enum(enum, f".{file.package}", file.package, ())

    def _enum(self, enum: descriptor_pb2.EnumDescriptorProto, scope: str, package: str,
              path: tuple[str, ...]) -> None:
        # Foxglove names a nested enum by its parents and its name run together: foxglove.Log.Level → LogLevel
        values = [(value.name, value.number) for value in enum.value]
        self.enums[f"{scope}.{enum.name}"] = (f"{package}.{''.join((*path, enum.name))}", values)

    def _message(self, message: descriptor_pb2.DescriptorProto, scope: str, package: str,
                 path: tuple[str, ...]) -> None:
        full = f"{scope}.{message.name}"
        self.messages[full] = _Message(full[1:], list(message.field))
        for nested in message.nested_type:
            self._message(nested, full, package, (*path, message.name))
        for enum in message.enum_type:
            self._enum(enum, full, package, (*path, message.name))

    def json_schema(self, full_name: str) -> dict[str, Any]:
        message = self.messages[full_name]
        properties = {f.name: self._field_schema(f) for f in message.fields}
        return {
            "title": message.title,
            "type": "object",
            "properties": properties,
            "required": [f.name for f in message.fields if not f.proto3_optional],
        }

    def _field_schema(self, f: descriptor_pb2.FieldDescriptorProto) -> dict[str, Any]:
        if f.type in (_T.TYPE_DOUBLE, _T.TYPE_FLOAT):
            schema: dict[str, Any] = {"type": "number"}
        elif f.type in _UNSIGNED:
            schema = {"type": "integer", "minimum": 0}
        elif f.type in _SIGNED:
            schema = {"type": "integer"}
        elif f.type == _T.TYPE_BOOL:
            schema = {"type": "boolean"}
        elif f.type == _T.TYPE_STRING:
            schema = {"type": "string"}
        elif f.type == _T.TYPE_BYTES:
            schema = {"type": "string", "contentEncoding": "base64"}
        elif f.type == _T.TYPE_ENUM:
            title, values = self.enums[f.type_name]
            schema = {"title": title, "oneOf": [{"title": n, "const": v} for n, v in values]}
        elif f.type == _T.TYPE_MESSAGE:
            known = _WELL_KNOWN.get(f.type_name)
            schema = copy.deepcopy(known) if known is not None else self.json_schema(f.type_name)
        else:
            raise ValueError(f"protobuf field type {f.type} of {f.name!r} has no JSON Schema rule")
        return {"type": "array", "items": schema} if f.label == _T.LABEL_REPEATED else schema


@functools.cache
def foxglove_json_schema(name: str) -> dict[str, Any]:
    """The JSON Schema of ``foxglove.<name>`` (e.g. ``"FrameTransforms"``) from the installed SDK.

    Returns a fresh copy each call is *not* guaranteed (cached): callers must not mutate it.
    """
    import foxglove.messages as messages  # the SDK's compiled module; imported on first use

    schema = getattr(messages, name).get_schema()
    if schema.encoding != "protobuf" or schema.name != f"foxglove.{name}":
        raise ValueError(f"foxglove SDK schema of {name} is {schema.name} ({schema.encoding}), expected protobuf")
    out = _Registry(bytes(schema.data)).json_schema(f".foxglove.{name}")
    out["$comment"] = f"Generated from the protobuf descriptor of foxglove-sdk {version('foxglove-sdk')}"
    return out


__all__ = ["foxglove_json_schema"]
