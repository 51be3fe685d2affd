"""Dataclasses from plain mappings, type-checked field by field, with the key path in every error.

The core packages (network, robot, control) describe their settings as dataclasses and must not
depend on Hydra or OmegaConf, so that a notebook or another framework can build them from a dict.
:func:`from_mapping` is the one converter they share: unknown keys are refused (a typo must not be
ignored), every value is checked against the field's type (``int``, ``float``, ``bool``, ``str``,
``X | None``, ``list[X]``, ``dict[str, X]``, nested dataclasses), and a field without a default must be
given. OmegaConf's ``DictConfig``/``ListConfig`` are mappings and sequences, so a composed config
works as it is. A field whose value's type its annotation cannot say (a connector, chosen by name among
registered classes) names its own converter in its metadata: ``field(metadata={PARSER: parse})``.

A field's range or choices are declared with the field, ``x: Annotated[float, Bounds("must be > 0", low=0,
low_open=True)]``, and :func:`check_bounds` reports the first value a mapping's fields refuse, naming the key,
with the words the bounds give. Cross-field checks live beside their class.
"""

from __future__ import annotations

import dataclasses
import numbers
import types
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar, Union

T = TypeVar("T")

#: A field whose default is this string must be given (OmegaConf's spelling of "missing").
REQUIRED = "???"

ErrorFactory = Callable[[str, str], Exception]

#: Field metadata key of a converter ``parse(value, key, error)`` used instead of the field's type.
PARSER = "typed_config.parse"


@dataclass(frozen=True)
class Bounds:
    """What a field admits, declared beside it (``Annotated[float, Bounds(...)]``), and the refusal's words.

    An interval (``low``/``high``, each closed unless ``*_open``), whole numbers only (``integer``), a set of
    ``choices``, and ``also``: values admitted besides (e.g. 0 beside an interval of negative rewards). Several
    on one field are checked in their order (a sign first, then a cap, each with its own words)."""

    allowed: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    choices: tuple[Any, ...] | None = None
    also: tuple[float, ...] = ()

    def admits(self, value: Any) -> bool:
        if self.choices is not None:
            return isinstance(value, str | numbers.Real) and not isinstance(value, bool) and value in self.choices
        if isinstance(value, bool) or not isinstance(value, numbers.Real):  # numpy's numbers too
            return False
        if value in self.also:
            return True
        if self.integer and value != int(value):
            return False
        if self.low is not None and not (value > self.low if self.low_open else value >= self.low):
            return False
        return self.high is None or bool(value < self.high if self.high_open else value <= self.high)


#: The bounds many fields share.
POSITIVE = Bounds("must be > 0", low=0.0, low_open=True)
NON_NEGATIVE = Bounds("must be ≥ 0", low=0.0)


def _admits_null(tp: Any) -> bool:
    inner = typing.get_args(tp)[0] if typing.get_origin(tp) is typing.Annotated else tp
    return typing.get_origin(inner) in (Union, types.UnionType) and type(None) in typing.get_args(inner)


def field_bounds(cls: type) -> dict[str, tuple[Bounds, ...]]:
    """The :class:`Bounds` each field of the dataclass ``cls`` declares (fields without any left out)."""
    hints = typing.get_type_hints(cls, include_extras=True)
    out = {}
    for f in dataclasses.fields(cls):
        extras = getattr(hints[f.name], "__metadata__", ())
        bounds = tuple(b for b in extras if isinstance(b, Bounds))
        if bounds:
            out[f.name] = bounds
    return out


def check_bounds(cls: type, values: Mapping[str, Any], key: str,
                 error: Callable[[str, Any, str], Exception]) -> None:
    """Refuse the first value of ``values`` (a config mapping, as written) that its field's bounds in ``cls``
    do not admit: ``error(f"{key}.{field}", value, bounds.allowed)``. A null is left to the field's type: a
    field typed ``X | None`` admits it (off), any other refuses it when the mapping is converted."""
    hints = typing.get_type_hints(cls, include_extras=True)
    for name, bounds in field_bounds(cls).items():
        if name not in values or (values[name] is None and _admits_null(hints[name])):
            continue
        for bound in bounds:
            if not bound.admits(values[name]):
                raise error(f"{key}.{name}", values[name], bound.allowed)


def _kind(value: Any) -> str:
    return f"{type(value).__name__} {value!r}"


def from_mapping(cls: type[T], data: Any, key: str, error: ErrorFactory) -> T:
    """An instance of the dataclass ``cls`` from ``data``; ``error(key, problem)`` makes the exception."""
    if not isinstance(data, Mapping):
        raise error(key, f"expected a mapping of {cls.__name__} settings, got {_kind(data)}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(str(k) for k in data if k not in fields)
    if unknown:
        raise error(f"{key}.{unknown[0]}", f"unknown key; {cls.__name__} has: {', '.join(fields)}")
    values = {}
    for name, f in fields.items():
        if name in data:
            parse = f.metadata.get(PARSER)
            if parse is not None:
                values[name] = parse(data[name], f"{key}.{name}", error)
            else:
                values[name] = convert(hints[name], data[name], f"{key}.{name}", error)
        elif (f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING) or f.default == REQUIRED:
            raise error(f"{key}.{name}", "is missing")
    return cls(**values)


def convert(tp: Any, value: Any, key: str, error: ErrorFactory) -> Any:
    """``value`` checked against the type ``tp`` (and converted: an int where a float goes)."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin in (Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        if len(inner) != 1:
            raise TypeError(f"{key}: only X | None unions are supported")
        return convert(inner[0], value, key, error)
    if tp is Any:
        return value
    if value is None:
        raise error(key, "must not be null")
    if dataclasses.is_dataclass(tp):
        return from_mapping(tp, value, key, error)
    if origin is list:
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
            raise error(key, f"must be a list, got {_kind(value)}")
        return [convert(args[0], v, f"{key}.{i}", error) for i, v in enumerate(value)]
    if origin is dict:
        if not isinstance(value, Mapping):
            raise error(key, f"must be a mapping, got {_kind(value)}")
        return {str(k): convert(args[1], v, f"{key}.{k}", error) for k, v in value.items()}
    if tp is bool:
        if not isinstance(value, bool):
            raise error(key, f"must be true or false, got {_kind(value)}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise error(key, f"must be an integer, got {_kind(value)}")
        return int(value)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise error(key, f"must be a number, got {_kind(value)}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise error(key, f"must be a string, got {_kind(value)}")
        return value
    raise TypeError(f"{key}: unsupported field type {tp!r}")


def parse_scalar(text: str) -> Any:
    """A command-line value as Hydra reads it: int, float (also nan, inf), true/false, null, or YAML."""
    import yaml

    for parse in (int, float):
        try:
            return parse(text)
        except ValueError:
            pass
    return yaml.safe_load(text)
