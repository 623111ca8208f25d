"""What every schema shares: the configs folder, the :class:`Schema` base whose ``__post_init__``
checks each field against its annotation and the values declared with it (:func:`choice`,
:func:`number`), and :func:`build`, a schema instance from a config node or a plain mapping.

Types are strict: an ``int`` field takes no ``2.0``, ``True`` or ``"2"``; a ``float`` field takes
any finite int or float; a ``bool`` field only ``true``/``false``. Every error is a ``ValueError``
that starts with the dotted field (``method.actor.depth: must be >= 1, got 0``).
"""
from __future__ import annotations

import dataclasses
import functools
import math
import operator
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar, TypeVar

from omegaconf import DictConfig, OmegaConf

CONFIG_DIR = Path(__file__).resolve().parents[2] / "configs"
INT64 = 2**63
BOUNDS = {"ge": (">=", operator.ge), "gt": (">", operator.gt), "le": ("<=", operator.le), "lt": ("<", operator.lt)}


def choice(*allowed: str, **kwargs):
    """A ``str`` field whose value is one of ``allowed``."""
    return dataclasses.field(metadata={"choices": allowed}, **kwargs)


def number(*, ge=None, gt=None, le=None, lt=None, **kwargs):
    """An ``int`` or ``float`` field within the bounds given (``ge``: >=, ``gt``: >, ...)."""
    bounds = {k: v for k, v in dict(ge=ge, gt=gt, le=le, lt=lt).items() if v is not None}
    return dataclasses.field(metadata={"bounds": bounds}, **kwargs)


def _finite(x) -> bool:
    try:
        return math.isfinite(x)
    except OverflowError:  # an int beyond the float range
        return False


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and _finite(x)


def _type_error(value, typ) -> str | None:
    """What is wrong with ``value`` for the annotation ``typ`` (None: nothing); ``Optional[T]``
    takes None or what ``T`` takes."""
    if _optional(typ):
        return None if value is None else _type_error(value, _optional(typ))
    if typ is bool and not isinstance(value, bool):
        return "must be true or false"
    if typ is int and (isinstance(value, bool) or not isinstance(value, int)):
        return "must be an integer"
    if typ is int and not -INT64 <= value < INT64:
        return "must fit in a 64-bit integer"
    if typ is float and not _is_number(value):
        return "must be a finite number"
    if typ is str and not isinstance(value, str):
        return "must be a string"
    if typing.get_origin(typ) is list and not (isinstance(value, (list, tuple)) and all(map(_is_number, value))):
        return "must be a list of finite numbers"
    return None


def _optional(typ):
    """``T`` of an ``Optional[T]`` annotation, else None."""
    args = typing.get_args(typ)
    if typing.get_origin(typ) is typing.Union and len(args) == 2 and type(None) in args:
        return next(a for a in args if a is not type(None))
    return None


S = TypeVar("S", bound="Schema")


@dataclasses.dataclass(kw_only=True)
class Schema:
    """A config node's schema: subclasses declare the fields, with :func:`choice` or :func:`number`
    where the values are limited, and add checks across fields in their own ``__post_init__``."""

    where: ClassVar[str] = ""  # the node's dotted path in the composed config, as errors name it

    @classmethod
    def fail(cls, field: str, msg: str) -> typing.NoReturn:
        """Raise the ``ValueError`` of ``field`` (a dotted path within this node)."""
        raise ValueError(f"{cls.where}.{field}: {msg}" if cls.where else f"{field}: {msg}")

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value, typ = getattr(self, f.name), _hints(type(self))[f.name]
            if isinstance(typ, type) and issubclass(typ, Schema):  # a nested node
                if not isinstance(value, typ):
                    setattr(self, f.name, build(typ, value))
                continue
            err = _type_error(value, typ)
            if err:
                self.fail(f.name, f"{err}, got {value!r}")
            allowed = f.metadata.get("choices")
            if allowed is not None and value not in allowed:
                self.fail(f.name, f"must be one of {list(allowed)}, got {value!r}")
            for bound, limit in f.metadata.get("bounds", {}).items() if value is not None else ():
                sign, ok = BOUNDS[bound]
                if not ok(value, limit):
                    self.fail(f.name, f"must be {sign} {limit}, got {value!r}")


@functools.cache
def _hints(schema: type) -> dict[str, Any]:
    return typing.get_type_hints(schema)


def build(schema: type[S], node: DictConfig | Mapping[str, Any], *, context: str = "") -> S:
    """``schema`` built from ``node`` (a config node or a plain mapping), checked: unknown keys,
    then missing ones, then every field; ``context`` ends the unknown- and missing-key errors."""
    names = [f.name for f in dataclasses.fields(schema)]
    if isinstance(node, DictConfig):
        missing = sorted(OmegaConf.missing_keys(node))
        if missing:
            schema.fail(missing[0], f"missing{context}")
        node = OmegaConf.to_container(node, resolve=True)
    if not isinstance(node, Mapping):
        raise ValueError(f"{schema.where}: must be a node with the keys {names}, got {node!r}")
    unknown = sorted(set(node) - set(names), key=str)
    if unknown:
        raise ValueError(f"{schema.where}: unknown key(s) {unknown}{context}; known keys are {sorted(names)}")
    required = [f.name for f in dataclasses.fields(schema)
                if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    missing = [n for n in required if n not in node]
    if missing:
        schema.fail(missing[0], f"missing{context}")
    return schema(**node)


def with_defaults(schema: type, node: DictConfig) -> DictConfig:
    """A copy of ``node`` with the default of each field of ``schema`` that it lacks, and so on into
    the nested schema nodes it has: a run's config.yaml (or a user's YAML) written before a field
    existed reads as having the field's default, the value such a run had."""
    out = node.copy()
    OmegaConf.set_struct(out, False)
    hints = _hints(schema)
    for f in dataclasses.fields(schema):
        if f.name not in out:
            if f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING:
                out[f.name] = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        elif dataclasses.is_dataclass(hints[f.name]) and isinstance(out[f.name], DictConfig):
            out[f.name] = with_defaults(hints[f.name], out[f.name])
    return out


def has_field(schema: type, dotted: str) -> bool:
    """Whether ``schema`` has the (nested, dotted) field ``dotted``: ``has_field(CTDESACConfig,
    "critic.batch_renorm")``."""
    head, _, rest = dotted.partition(".")
    if not dataclasses.is_dataclass(schema) or head not in {f.name for f in dataclasses.fields(schema)}:
        return False
    return not rest or has_field(_hints(schema)[head], rest)


def compose_file(folder: Path, name: str) -> DictConfig:
    """``folder/<name>.yaml`` with its Hydra ``defaults`` list merged in, as Hydra composes a group's
    option: entries of ``defaults`` are other files of the same folder, merged in order; ``_self_``
    marks where the file's own keys go (last if absent, as in Hydra 1.1+); the schema's entry
    (``/schema/...``) carries no values and is skipped. ``FileNotFoundError`` if there is no such file."""
    path = Path(folder) / f"{name}.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"no config {path}")
    own = OmegaConf.load(path)
    defaults = list(own.pop("defaults", []))
    if "_self_" not in defaults:
        defaults.append("_self_")
    parts = []
    for entry in defaults:
        if entry == "_self_":
            parts.append(own)
        elif isinstance(entry, str) and entry.startswith("/schema/"):
            continue
        elif isinstance(entry, str):
            parts.append(compose_file(folder, entry))
        else:
            raise ValueError(f"{path}: only plain names are supported in defaults, got {entry!r}")
    return OmegaConf.merge(*parts)
