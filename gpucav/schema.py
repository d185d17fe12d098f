"""Typed-config machinery shared by every Case section.

Every section of a Case is a frozen dataclass whose fields carry SI units in
their docstring-style comments.  This module turns nested dicts (JSON, CLI
``--set`` overrides) into those dataclasses and back, with checks a user can
act on:

* unknown keys are rejected with a did-you-mean hint,
* values are converted to the annotated type (enums by value or name, tuples,
  ``X | None``) or rejected naming the field and the expected type,
* ``validate_tree`` walks the tree and collects every problem at once: each
  section may define ``problems(self) -> list[str]`` with messages relative to
  the section; the walker prefixes the dotted path.

Sections never use ``assert`` for input checks.
"""
from __future__ import annotations

import dataclasses
import difflib
import enum
import json
import math
import types
import typing
from typing import Any, Union, get_args, get_origin, get_type_hints


class ConfigError(ValueError):
    """Bad user input; ``problems`` lists every message (each names its field)."""

    def __init__(self, problems: list[str] | str):
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        super().__init__("\n".join(self.problems))


def _hint(key: str, allowed: list[str]) -> str:
    close = difflib.get_close_matches(key, allowed, n=1)
    tail = f" (did you mean '{close[0]}'?)" if close else ""
    return f"{tail} allowed: {', '.join(sorted(allowed))}"


def _type_name(tp: Any) -> str:
    if isinstance(tp, type):
        if issubclass(tp, enum.Enum):
            return "one of " + ", ".join(repr(m.value) for m in tp)
        return tp.__name__
    return str(tp).replace("typing.", "")


def _is_union(tp: Any) -> bool:
    return get_origin(tp) in (Union, types.UnionType)


def convert(value: Any, tp: Any, path: str) -> Any:
    """Convert ``value`` to annotated type ``tp``; raise ConfigError naming ``path``."""
    if tp is Any:
        return value
    if _is_union(tp):
        args = get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        candidates = [a for a in args if a is not type(None)]
        for a in candidates:
            try:
                return convert(value, a, path)
            except ConfigError as e:
                errors.extend(e.problems)
        if len(candidates) == 1 or (isinstance(value, dict) and any(dataclasses.is_dataclass(a) for a in candidates)):
            raise ConfigError(errors)  # the inner messages name the exact field
        raise ConfigError(f"{path}: expected {' or '.join(_type_name(a) for a in args)}, got {value!r}")
    origin = get_origin(tp)
    if origin in (tuple, list):
        args = get_args(tp)
        if isinstance(value, str):
            value = [v for v in value.replace("[", "").replace("]", "").replace("(", "").replace(")", "").split(",") if v.strip()]
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{path}: expected a list, got {value!r}")
        if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
            return tuple(convert(v, args[0], f"{path}[{i}]") for i, v in enumerate(value))
        if origin is tuple and args:
            if len(value) != len(args):
                raise ConfigError(f"{path}: expected {len(args)} values, got {len(value)}")
            return tuple(convert(v, a, f"{path}[{i}]") for i, (v, a) in enumerate(zip(value, args)))
        inner = args[0] if args else Any
        return origin(convert(v, inner, f"{path}[{i}]") for i, v in enumerate(value))
    if dataclasses.is_dataclass(tp):
        if isinstance(value, tp):
            return value
        if not isinstance(value, dict):
            raise ConfigError(f"{path}: expected a section (mapping), got {value!r}")
        return from_dict(tp, value, path)
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        if isinstance(value, tp):
            return value
        for m in tp:
            if value == m.value or (isinstance(value, str) and value.lower() in (m.name.lower(), str(m.value).lower())):
                return m
        names = [str(m.value) for m in tp]
        raise ConfigError(f"{path}: {value!r} is not allowed;{_hint(str(value), names)}")
    if tp is bool:
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.lower() in ("true", "false", "1", "0", "yes", "no"):
            return value.lower() in ("true", "1", "yes")
        raise ConfigError(f"{path}: expected true/false, got {value!r}")
    if tp is int:
        if isinstance(value, bool):
            raise ConfigError(f"{path}: expected an integer, got {value!r}")
        if isinstance(value, int):
            return value
        if isinstance(value, float) and value.is_integer():
            return int(value)
        if isinstance(value, str):
            try:
                return int(value)
            except ValueError:
                pass
        raise ConfigError(f"{path}: expected an integer, got {value!r}")
    if tp is float:
        if isinstance(value, bool):
            raise ConfigError(f"{path}: expected a number, got {value!r}")
        if isinstance(value, (int, float)):
            return float(value)
        if isinstance(value, str):
            try:
                return float(value)
            except ValueError:
                pass
        raise ConfigError(f"{path}: expected a number, got {value!r}")
    if tp is str:
        if isinstance(value, str):
            return value
        raise ConfigError(f"{path}: expected a string, got {value!r}")
    return value


def from_dict(cls: type, data: dict, path: str = "") -> Any:
    """Build dataclass ``cls`` from ``data``; every unknown key and bad value is reported."""
    hints = get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    problems: list[str] = []
    kwargs = {}
    for key, value in data.items():
        full = f"{path}.{key}" if path else key
        if key not in fields:
            problems.append(f"{full}: unknown field;{_hint(key, list(fields))}")
            continue
        try:
            kwargs[key] = convert(value, hints[key], full)
        except ConfigError as e:
            problems.extend(e.problems)
    if problems:
        raise ConfigError(problems)
    try:
        return cls(**kwargs)
    except TypeError as e:  # a required field is missing
        raise ConfigError(f"{path or cls.__name__}: {e}") from None


def to_dict(obj: Any) -> Any:
    """Inverse of :func:`from_dict`: plain JSON-able data (enums by value)."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, enum.Enum):
        return obj.value
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    return obj


def validate_tree(obj: Any, path: str = "") -> list[str]:
    """Every problem in a dataclass tree, each prefixed with its dotted (``--set``) path.

    Besides each section's own ``problems()``, every float is checked here: NaN
    is refused everywhere, +-infinity too unless the field is listed in the
    section's ``UNBOUNDED`` class attribute (where infinity means "no bound").
    """
    out: list[str] = []
    if not dataclasses.is_dataclass(obj):
        return out
    own = getattr(obj, "problems", None)
    if callable(own):
        for msg in own():
            out.append(f"{path}.{msg}" if path else msg)
    unbounded = getattr(type(obj), "UNBOUNDED", frozenset())
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        sub = f"{path}.{f.name}" if path else f.name
        if dataclasses.is_dataclass(v):
            out.extend(validate_tree(v, sub))
        elif isinstance(v, (list, tuple)):
            for i, item in enumerate(v):
                if dataclasses.is_dataclass(item):
                    out.extend(validate_tree(item, f"{sub}.{i}"))
                else:
                    out.extend(non_finite_problems(item, f"{sub}.{i}", f.name in unbounded))
        else:
            out.extend(non_finite_problems(v, sub, f.name in unbounded))
    return out


def non_finite_problems(value: Any, path: str, infinity_ok: bool = False) -> list[str]:
    """A message if ``value`` (a number or nested tuple of numbers) holds NaN, or infinity where not allowed."""
    if isinstance(value, (list, tuple)):
        return [m for i, v in enumerate(value) for m in non_finite_problems(v, f"{path}.{i}", infinity_ok)]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return []
    if math.isnan(value):
        return [f"{path}: must be a number, got nan"]
    if math.isinf(value) and not infinity_ok:
        return [f"{path}: must be finite, got {value!r} (infinity means 'unbounded' only where the field says so)"]
    return []


def _strip_none(tp: Any) -> Any:
    """``X | None`` -> X (a section or tuple that may be absent); other types unchanged."""
    if _is_union(tp):
        non_none = [a for a in get_args(tp) if a is not type(None)]
        return non_none[0] if len(non_none) == 1 else tp
    return tp


def _element_type(tp: Any) -> Any | None:
    """The element type of ``tuple[X, ...]`` / ``list[X]`` (None if ``tp`` is not a sequence)."""
    tp = _strip_none(tp)
    if get_origin(tp) not in (tuple, list):
        return None
    args = get_args(tp)
    return args[0] if args else Any


def _default_data(tp: Any) -> Any:
    """Plain data of a section's defaults (for a section that is None in the case)."""
    return to_dict(tp()) if dataclasses.is_dataclass(tp) else {}


def set_path(data: dict, dotted: str, raw: str, cls: type) -> None:
    """Apply one ``--set a.b.c=value`` override to the nested dict ``data`` (``cls``'s to_dict form).

    Each key is checked against the dataclass tree of ``cls``: a field of a
    section by name, an element of a tuple by index (``fluid.axes.0.cells``) or,
    for a tuple of sections that have a ``name`` field, by name
    (``fluid.materials.water.gamma``).  A wrong key fails naming the path and the
    valid fields, indices or names.  A section that is currently ``None`` is
    created from its defaults.  The raw string is stored (JSON-decoded when it
    parses); :func:`from_dict` converts it to the field type.
    """
    keys = dotted.split(".")
    if not all(keys):
        raise ConfigError(f"{dotted}: empty key in the path")
    node: Any = data
    tp: Any = cls
    for depth, key in enumerate(keys):
        here = ".".join(keys[: depth + 1])
        parent = ".".join(keys[:depth]) or cls.__name__
        last = depth == len(keys) - 1
        tp = _strip_none(tp)
        elem = _element_type(tp)
        if isinstance(tp, type) and dataclasses.is_dataclass(tp):
            hints = get_type_hints(tp)
            names = [f.name for f in dataclasses.fields(tp)]
            if key not in names:
                raise ConfigError(f"{here}: unknown field;{_hint(key, names)}")
            sub_tp = hints[key]
            slot = key
        elif elem is not None:
            if not isinstance(node, list):
                raise ConfigError(f"{here}: '{parent}' is empty (None); set it whole, e.g. {parent}=[...]")
            slot = _element_slot(node, key, elem, here, parent)
            sub_tp = elem
        else:
            raise ConfigError(f"{here}: '{parent}' is a value, not a section or a list")
        if last:
            node[slot] = None if raw.lower() in ("none", "null") else _parse_scalar(raw)
            return
        child_tp = _strip_none(sub_tp)
        child = node[slot] if isinstance(node, list) else node.get(slot)
        if child is None or not isinstance(child, (dict, list)):
            if _element_type(child_tp) is not None:
                raise ConfigError(f"{'.'.join(keys[: depth + 2])}: '{here}' is empty (None); "
                                  f"set it whole, e.g. {here}=[...]")
            child = _default_data(child_tp)
            node[slot] = child
        node, tp = child, sub_tp


def _element_slot(items: list, key: str, elem: Any, here: str, parent: str) -> int:
    """Index of the element ``key`` (an index, or a name when the elements are named sections)."""
    named = (isinstance(elem, type) and dataclasses.is_dataclass(elem)
             and "name" in {f.name for f in dataclasses.fields(elem)})
    labels = [str(i) for i in range(len(items))]
    if named:
        labels += [f"{item.get('name')!s}" for item in items if isinstance(item, dict)]
    if key.lstrip("-").isdigit():
        i = int(key)
        if 0 <= i < len(items):
            return i
        raise ConfigError(f"{here}: index {i} out of range; '{parent}' has {len(items)} elements "
                          f"(valid: {', '.join(labels) or 'none'})")
    if named:
        hits = [i for i, item in enumerate(items) if isinstance(item, dict) and item.get("name") == key]
        if len(hits) == 1:
            return hits[0]
        if len(hits) > 1:
            raise ConfigError(f"{here}: {len(hits)} elements of '{parent}' are named {key!r}; use an index "
                              f"({', '.join(map(str, hits))})")
    raise ConfigError(f"{here}: no element {key!r} in '{parent}';{_hint(key, labels)}")


def flat_paths(obj: Any, prefix: str = "") -> list[tuple[str, Any]]:
    """Every leaf of a dataclass tree as (dotted --set path, value); tuple elements by index."""
    out: list[tuple[str, Any]] = []
    if dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            out += flat_paths(getattr(obj, f.name), f"{prefix}.{f.name}" if prefix else f.name)
    elif isinstance(obj, (list, tuple)) and obj and any(dataclasses.is_dataclass(v) or isinstance(v, (list, tuple))
                                                       for v in obj):
        for i, v in enumerate(obj):
            out += flat_paths(v, f"{prefix}.{i}")
    else:
        out.append((prefix, to_dict(obj)))
    return out


def _parse_scalar(raw: str) -> Any:
    try:
        return json.loads(raw)
    except ValueError:
        return raw


def positive(value: float, name: str, unit: str = "") -> list[str]:
    """A problem message if ``value`` is not > 0 (helper for ``problems``)."""
    return [] if value > 0 else [f"{name}: must be > 0 {unit}, got {value!r}".replace("  ", " ")]


def in_range(value: float, name: str, lo: float, hi: float, unit: str = "") -> list[str]:
    """A problem message if ``value`` is outside ``[lo, hi]``."""
    if lo <= value <= hi:
        return []
    return [f"{name}: must be in [{lo}, {hi}] {unit}, got {value!r}".replace("  ", " ")]


__all__ = ["ConfigError", "convert", "from_dict", "to_dict", "validate_tree", "set_path", "flat_paths", "positive",
           "in_range", "non_finite_problems"]
_ = typing  # keep typing importable for forward references in sections
