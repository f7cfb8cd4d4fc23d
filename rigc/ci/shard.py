"""`--shard K/N`: a CI matrix of N jobs splits one batch with no coordination between them.

A spec belongs to shard (sha256(path as given) mod N) + 1: stable across runs, machines and
Python versions (unlike hash(), which is salted per process), independent of the other specs
(adding one never moves another), and the N shards are disjoint and cover the batch.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from typing import TypeVar

from rigc.diagnostics import UsageError

T = TypeVar("T")

_SHARD = re.compile(r"^\s*(\d+)\s*/\s*(\d+)\s*$")


def parse_shard(text: str | None, command: str) -> tuple[int, int] | None:
    """(K, N) from 'K/N' with 1 <= K <= N, None for no sharding; anything else a usage error."""
    if text is None:
        return None
    match = _SHARD.match(text)
    if not match or not 1 <= int(match[1]) <= int(match[2]):
        raise UsageError(
            f"rigc {command}: --shard '{text}' is not K/N with 1 <= K <= N (e.g. --shard 2/4: the second of 4 shards)"
        )
    return int(match[1]), int(match[2])


def shard_of(path: str, n: int) -> int:
    """The 1-based shard of the spec path `path` (as given on the command line) among n."""
    import hashlib  # start-up: 3 ms (OpenSSL) that only a --shard run needs

    digest = hashlib.sha256(path.encode("utf-8", "surrogateescape")).digest()
    return int.from_bytes(digest[:8], "big") % n + 1


def select(items: Sequence[T], shard: tuple[int, int] | None, path: Callable[[T], str]) -> list[T]:
    """The items whose spec `path(item)` falls in `shard` (all of them without one), in order."""
    if shard is None:
        return list(items)
    k, n = shard
    return [item for item in items if shard_of(path(item), n) == k]
