"""The replay buffer's transitions packed for a checkpoint, lossless and about a tenth the size.

A transition holds its observation twice: as ``observation`` and, one slot earlier, as the
previous transition's ``("next", "observation")`` (the collector's ``[E, T]`` batch is stored
env by env, so slot ``i + 1`` is the step after slot ``i`` except at episode ends and where the
ring buffer wraps). :func:`pack` therefore keeps a ``next`` entry only where it differs, bit for
bit, from the following slot's entry of the same name, and deflates every array (zlib level 1:
about 60 % of the observation's entries are zeros). :func:`unpack` rebuilds the storage value for
value, the nested batch sizes included. Only the ``length`` filled slots are written; the
others come back as zeros, which nothing reads before the writer fills them.
"""
from __future__ import annotations

import zlib
from concurrent.futures import ThreadPoolExecutor

import torch
from tensordict import TensorDict, TensorDictBase, is_tensor_collection

FORMAT = 1
LEVEL = 1  # zlib level: 5x smaller on these observations at ~100 MB/s; level 6 is 2x slower for 20 % less
CHUNK = 1 << 23  # bytes per compressed piece, so that pieces deflate on several threads
_BITS = {1: torch.uint8, 2: torch.int16, 4: torch.int32, 8: torch.int64}


def _bits(x: torch.Tensor) -> torch.Tensor:
    """``x``'s bytes as integers of the same width: equality that tells -0.0 from 0.0 and NaN
    from itself the way a file does."""
    return x.view(_BITS[x.element_size()]) if x.dtype != torch.bool else x


def _key(key: str | tuple) -> tuple:
    return (key,) if isinstance(key, str) else key


def _deflate(x: torch.Tensor, pool: ThreadPoolExecutor) -> dict:
    raw = x.detach().cpu().contiguous().reshape(-1).view(torch.uint8).numpy()
    pieces = pool.map(lambda start: zlib.compress(raw[start:start + CHUNK], LEVEL), range(0, raw.size, CHUNK))
    return {"dtype": str(x.dtype).removeprefix("torch."), "shape": list(x.shape),
            "pieces": [torch.frombuffer(bytearray(p), dtype=torch.uint8) for p in pieces]}


def _inflate(packed: dict) -> torch.Tensor:
    raw = b"".join(zlib.decompress(p.numpy().tobytes()) for p in packed["pieces"])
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
    with ThreadPoolExecutor(max(1, torch.get_num_threads())) as pool:
        for key, value in leaves.items():
            twin = leaves.get(key[1:]) if key[0] == "next" else None
            if twin is not None and twin.shape == value.shape and twin.dtype == value.dtype:
                differs = (_bits(value) != _bits(twin.roll(-1, 0))).reshape(length, -1).any(-1)
                out["follows"][".".join(key)] = {"differs": _deflate(differs, pool), "rows": _deflate(value[differs], pool)}
            else:
                out["leaves"][".".join(key)] = _deflate(value, pool)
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
