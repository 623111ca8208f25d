"""The replay buffer's transitions packed for a checkpoint, lossless and about a tenth the size.

A transition holds its observation twice: as ``observation`` and, one slot earlier, as the
previous transition's ``("next", "observation")`` (the collector's ``[E, T]`` batch is stored
env by env, so slot ``i + 1`` is the step after slot ``i`` except at episode ends and where the
ring buffer wraps). :func:`pack` therefore keeps a ``next`` entry only where it differs, bit for
bit, from the following slot's entry of the same name, and compresses every array (Zstandard
level 1: about 60 % of the observation's entries are zeros; it takes the observation to 14 % of
its size about 5x faster than zlib level 1 gives 20 %). :func:`unpack` rebuilds the storage value
for value, the nested batch sizes included. Only the ``length`` filled slots are written; the
others come back as zeros, which nothing reads before the writer fills them.
"""
from __future__ import annotations

import math

import torch
import zstandard
from tensordict import TensorDict, TensorDictBase, is_tensor_collection

FORMAT = 1
LEVEL = 1  # Zstandard level: level 3 is 1.6x slower for under 1 % less
_BITS = {1: torch.uint8, 2: torch.int16, 4: torch.int32, 8: torch.int64}


def _bits(x: torch.Tensor) -> torch.Tensor:
    """``x``'s bytes as integers of the same width: equality that tells -0.0 from 0.0 and NaN
    from itself the way a file does."""
    return x.view(_BITS[x.element_size()]) if x.dtype != torch.bool else x


def _rows_differ(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """``[len(a)]`` bool: row ``i`` of ``a`` and of ``b`` differ in some bit."""
    return (_bits(a) != _bits(b)).reshape(a.shape[0], math.prod(a.shape[1:])).any(-1)


def _key(key: str | tuple) -> tuple:
    return (key,) if isinstance(key, str) else key


def _deflate(x: torch.Tensor) -> dict:
    raw = x.detach().cpu().contiguous().reshape(-1).view(torch.uint8).numpy()
    threads = torch.get_num_threads()  # zstd's worker threads: the run's own torch threads
    blob = zstandard.ZstdCompressor(level=LEVEL, threads=threads if threads > 1 else 0).compress(raw)
    return {"dtype": str(x.dtype).removeprefix("torch."), "shape": list(x.shape),
            "data": torch.frombuffer(bytearray(blob), dtype=torch.uint8)}


def _inflate(packed: dict) -> torch.Tensor:
    raw = zstandard.ZstdDecompressor().decompress(packed["data"].numpy().tobytes())
    flat = torch.frombuffer(bytearray(raw), dtype=torch.uint8) if raw else torch.empty(0, dtype=torch.uint8)
    return flat.view(getattr(torch, packed["dtype"])).reshape(packed["shape"])


def pack(storage: TensorDictBase, length: int) -> dict:
    """The first ``length`` slots of ``storage`` (a ``[capacity, ...]`` tensordict) as a dict of
    plain types and uint8 tensors, which ``torch.load(..., weights_only=True)`` reads."""
    filled = storage[:length]
    leaves = {_key(k): v for k, v in filled.items(True, True)}
    out: dict = {"format": FORMAT, "capacity": storage.shape[0], "length": length,
                 "groups": {".".join(_key(k)): list(v.batch_size) for k, v in storage.items(True) if is_tensor_collection(v)},
                 "leaves": {}, "follows": {}}
    for key, value in leaves.items():
        twin = leaves.get(key[1:]) if key[0] == "next" else None
        if twin is not None and twin.shape == value.shape and twin.dtype == value.dtype:
            differs = torch.empty(length, dtype=torch.bool, device=value.device)  # value[i] != twin[i + 1 mod length]
            differs[:-1] = _rows_differ(value[:-1], twin[1:])
            differs[-1:] = _rows_differ(value[-1:], twin[:1])
            out["follows"][".".join(key)] = {"differs": _deflate(differs), "rows": _deflate(value[differs])}
        else:
            out["leaves"][".".join(key)] = _deflate(value)
    return out


def unpack(packed: dict, device: torch.device | str | None = None) -> TensorDict:
    """The storage :func:`pack` was given, ``[capacity, ...]`` on ``device``; the slots past
    ``length`` are zeros."""
    if packed.get("format") != FORMAT:
        raise ValueError(f"replay buffer format {packed.get('format')!r} is not {FORMAT}")
    capacity, length = packed["capacity"], packed["length"]
    storage = TensorDict({}, batch_size=[capacity], device=device)
    for name, batch in sorted(packed["groups"].items(), key=lambda kv: kv[0].count(".")):
        storage.set(tuple(name.split(".")), TensorDict({}, batch_size=batch, device=device))
    values = {tuple(k.split(".")): _inflate(v) for k, v in packed["leaves"].items()}
    for name, enc in packed["follows"].items():
        key = tuple(name.split("."))
        value = values[key[1:]].roll(-1, 0)
        value[_inflate(enc["differs"])] = _inflate(enc["rows"])
        values[key] = value
    for key, value in values.items():
        full = torch.zeros((capacity, *value.shape[1:]), dtype=value.dtype, device=device)
        full[:length] = value
        storage.set(key, full)
    return storage
