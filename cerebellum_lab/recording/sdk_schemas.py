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

from . import protowire as pw

_UNSIGNED = {4, 6, 7, 13}  # uint64, fixed64, fixed32, uint32
_SIGNED = {3, 5, 15, 16, 17, 18}  # int64, int32, sfixed32, sfixed64, sint32, sint64
_DOUBLE, _FLOAT, _BOOL, _STRING, _MESSAGE, _BYTES, _ENUM = 1, 2, 8, 9, 11, 12, 14
_REPEATED = 3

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
class _Field:
    name: str = ""
    label: int = 1
    type: int = 0
    type_name: str = ""
    optional: bool = False


@dataclass
class _Message:
    title: str
    fields: list[_Field] = field(default_factory=list)


def _text(value: int | bytes) -> str:
    assert isinstance(value, bytes)
    return value.decode()


def _parse_field(data: bytes) -> _Field:
    f = _Field()
    for number, _, value in pw.fields(data):
        if number == 1:
            f.name = _text(value)
        elif number == 4:
            f.label = int(value)  # type: ignore[arg-type]
        elif number == 5:
            f.type = int(value)  # type: ignore[arg-type]
        elif number == 6:
            f.type_name = _text(value)
        elif number == 17:
            f.optional = bool(value)
    return f


def _parse_enum(data: bytes) -> tuple[str, list[tuple[str, int]]]:
    name, values = "", []
    for number, _, value in pw.fields(data):
        if number == 1:
            name = _text(value)
        elif number == 2:
            v_name, v_number = "", 0
            for n2, _, v2 in pw.fields(value):  # type: ignore[arg-type]
                if n2 == 1:
                    v_name = _text(v2)
                elif n2 == 2:
                    v_number = int(v2)  # type: ignore[arg-type]
                    v_number = v_number - (1 << 64) if v_number >= 1 << 63 else v_number
            values.append((v_name, v_number))
    return name, values


class _Registry:
    """Messages and enums of a FileDescriptorSet, by full name (``.foxglove.Log.Level``)."""

    def __init__(self, descriptor_set: bytes) -> None:
        self.messages: dict[str, _Message] = {}
        self.enums: dict[str, tuple[str, list[tuple[str, int]]]] = {}
        for number, _, file in pw.fields(descriptor_set):
            if number == 1:
                self._file(file)  # type: ignore[arg-type]

    def _file(self, data: bytes) -> None:
        package, bodies, enums = "", [], []
        for number, _, value in pw.fields(data):
            if number == 2:
                package = _text(value)
            elif number == 4:
                bodies.append(value)
            elif number == 5:
                enums.append(value)
        for body in bodies:
            self._message(body, f".{package}", package, ())  # type: ignore[arg-type]
        for body in enums:
            self._enum(body, f".{package}", package, ())  # type: ignore[arg-type]

    def _enum(self, data: bytes, scope: str, package: str, path: tuple[str, ...]) -> None:
        name, values = _parse_enum(data)
        # Foxglove names a nested enum by its parents and its name run together: foxglove.Log.Level → LogLevel
        self.enums[f"{scope}.{name}"] = (f"{package}.{''.join((*path, name))}", values)

    def _message(self, data: bytes, scope: str, package: str, path: tuple[str, ...]) -> None:
        name, fields, nested, enums = "", [], [], []
        for number, _, value in pw.fields(data):
            if number == 1:
                name = _text(value)
            elif number == 2:
                fields.append(_parse_field(value))  # type: ignore[arg-type]
            elif number == 3:
                nested.append(value)
            elif number == 4:
                enums.append(value)
        full = f"{scope}.{name}"
        self.messages[full] = _Message(full[1:], fields)
        for body in nested:
            self._message(body, full, package, (*path, name))  # type: ignore[arg-type]
        for body in enums:
            self._enum(body, full, package, (*path, name))  # type: ignore[arg-type]

    def json_schema(self, full_name: str) -> dict[str, Any]:
        message = self.messages[full_name]
        properties = {f.name: self._field_schema(f) for f in message.fields}
        return {
            "title": message.title,
            "type": "object",
            "properties": properties,
            "required": [f.name for f in message.fields if not f.optional],
        }

    def _field_schema(self, f: _Field) -> dict[str, Any]:
        if f.type in (_DOUBLE, _FLOAT):
            schema: dict[str, Any] = {"type": "number"}
        elif f.type in _UNSIGNED:
            schema = {"type": "integer", "minimum": 0}
        elif f.type in _SIGNED:
            schema = {"type": "integer"}
        elif f.type == _BOOL:
            schema = {"type": "boolean"}
        elif f.type == _STRING:
            schema = {"type": "string"}
        elif f.type == _BYTES:
            schema = {"type": "string", "contentEncoding": "base64"}
        elif f.type == _ENUM:
            title, values = self.enums[f.type_name]
            schema = {"title": title, "oneOf": [{"title": n, "const": v} for n, v in values]}
        elif f.type == _MESSAGE:
            known = _WELL_KNOWN.get(f.type_name)
            schema = copy.deepcopy(known) if known is not None else self.json_schema(f.type_name)
        else:
            raise ValueError(f"protobuf field type {f.type} of {f.name!r} has no JSON Schema rule")
        return {"type": "array", "items": schema} if f.label == _REPEATED else schema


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
