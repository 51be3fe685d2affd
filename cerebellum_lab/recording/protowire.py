"""The protobuf wire format, the little of it the recorder needs (no ``protobuf`` package required).

Why by hand: the foxglove SDK describes its message types only as protobuf ``FileDescriptorSet``
bytes (``foxglove.messages.X.get_schema().data``), and the compact spike channel is protobuf so that
Foxglove decodes it without a plug-in. Reading a descriptor and writing/reading one flat message of
packed integers take varints and length-delimited fields only; groups and the fixed-width wire
types are skipped or read as raw integers (https://protobuf.dev/programming-guides/encoding/).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

VARINT, I64, LEN, I32 = 0, 1, 2, 5


def varint(n: int) -> bytes:
    """Base-128 varint of a non-negative integer."""
    if n < 0:
        raise ValueError(f"varints here are unsigned, got {n}")
    out = bytearray()
    while True:
        byte = n & 0x7F
        n >>= 7
        if n:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def field_varint(number: int, value: int) -> bytes:
    return varint(number << 3 | VARINT) + varint(int(value))


def field_bytes(number: int, value: bytes) -> bytes:
    return varint(number << 3 | LEN) + varint(len(value)) + value


def field_string(number: int, value: str) -> bytes:
    return field_bytes(number, value.encode())


def packed_varints(values: np.ndarray) -> bytes:
    """The payload of a packed ``repeated uint32/uint64`` field (values must be >= 0)."""
    a = np.asarray(values, dtype=np.uint64).ravel()
    if a.size and int(a.max()) < 0x80:  # the common case here (steps < 80, a few neurons): 1 byte each
        return a.astype(np.uint8).tobytes()
    return b"".join(varint(int(v)) for v in a.tolist())


def read_varint(data: bytes, pos: int) -> tuple[int, int]:
    """(value, position after it); raises ValueError on a truncated varint."""
    result = shift = 0
    while True:
        if pos >= len(data):
            raise ValueError("truncated varint")
        byte = data[pos]
        pos += 1
        result |= (byte & 0x7F) << shift
        if not byte & 0x80:
            return result, pos
        shift += 7
        if shift > 63:
            raise ValueError("varint longer than 64 bits")


def fields(data: bytes) -> Iterator[tuple[int, int, int | bytes]]:
    """(field number, wire type, value) of each field of a message: ints for VARINT/I64/I32, bytes for LEN."""
    pos = 0
    while pos < len(data):
        key, pos = read_varint(data, pos)
        number, wire = key >> 3, key & 7
        if wire == VARINT:
            value, pos = read_varint(data, pos)
            yield number, wire, value
        elif wire == LEN:
            size, pos = read_varint(data, pos)
            if pos + size > len(data):
                raise ValueError("truncated length-delimited field")
            yield number, wire, data[pos:pos + size]
            pos += size
        elif wire in (I64, I32):
            width = 8 if wire == I64 else 4
            if pos + width > len(data):
                raise ValueError("truncated fixed-width field")
            yield number, wire, int.from_bytes(data[pos:pos + width], "little")
            pos += width
        else:
            raise ValueError(f"unsupported wire type {wire}")


def unpack_varints(payload: bytes) -> np.ndarray:
    """The values of a packed varint field, as int64."""
    raw = np.frombuffer(payload, dtype=np.uint8)
    if not raw.size or raw.max() < 0x80:  # every value one byte
        return raw.astype(np.int64)
    out, pos = [], 0
    while pos < len(payload):
        value, pos = read_varint(payload, pos)
        out.append(value)
    return np.array(out, dtype=np.int64)


__all__ = [
    "I32",
    "I64",
    "LEN",
    "VARINT",
    "field_bytes",
    "field_string",
    "field_varint",
    "fields",
    "packed_varints",
    "read_varint",
    "unpack_varints",
    "varint",
]
