"""Reads a ``.viser`` recording back into messages and numpy arrays (the client's decoding, in Python).

Layout (viser.infra.StateSerializer.serialize): 8-byte little-endian inner size, then one zstd
frame holding an 8-byte msgpack length, the msgpack payload and the 8-byte-aligned binary buffers
that ``{"__binary_index", "dtype"}`` placeholders point at.
"""

from __future__ import annotations

import msgspec
import numpy as np
import zstandard


def decode(raw: bytes) -> dict:
    inner_size = int.from_bytes(raw[:8], "little")
    inner = zstandard.ZstdDecompressor().decompress(raw[8:], max_output_size=inner_size)
    assert len(inner) == inner_size
    n = int.from_bytes(inner[:8], "little")
    payload = msgspec.msgpack.decode(inner[8 : 8 + n])
    buffers, offset = [], 8 + n
    for length in payload["binaryBufferLengths"]:
        offset += (8 - offset % 8) % 8
        buffers.append(inner[offset : offset + length])
        offset += length

    def resolve(obj):
        if isinstance(obj, dict):
            if "__binary_index" in obj and "dtype" in obj:
                return np.frombuffer(buffers[obj["__binary_index"]], dtype=np.dtype(obj["dtype"]))
            return {k: resolve(v) for k, v in obj.items()}
        if isinstance(obj, list):
            return [resolve(v) for v in obj]
        return obj

    payload["messages"] = [(t, resolve(m)) for t, m in payload["messages"]]
    return payload


def created(payload: dict, name: str) -> dict:
    """The message that created scene node ``name`` (the first with that name and props)."""
    for _, m in payload["messages"]:
        if m.get("name") == name and "props" in m:
            return m
    raise KeyError(name)


def updates(payload: dict, name: str, kind: str) -> list[tuple[float, dict]]:
    return [(t, m) for t, m in payload["messages"] if m.get("name") == name and m["type"] == kind]
