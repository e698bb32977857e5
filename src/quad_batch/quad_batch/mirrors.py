"""Which batched forms are in force: a batched class restates one scalar implementation, and
flies a registered name only while the registry holds that implementation under it.  A user
who registers a name again with a class of their own (a variant of a built-in law, sensor or
wind model) gets their code, per case through ``adapter``, not the built-in's batched twin.
"""
from __future__ import annotations

from typing import Any, Mapping

from quad_common.registry import Registry


def mirrors(registry: Registry[Any], name: str, mirrored: Mapping[str, Any]) -> bool:
    """Whether ``name`` is registered with the factory a batched form restates (a name
    without a recorded factory, e.g. a test's batched law, counts as mirrored)."""
    if name not in registry.names():
        return False
    return name not in mirrored or registry.entry(name).factory is mirrored[name]


def current(batched: Mapping[str, type], registry: Registry[Any],
            mirrored: Mapping[str, Any]) -> dict[str, type]:
    """The batched laws whose names the registry still holds with their scalar class."""
    return {n: c for n, c in batched.items() if mirrors(registry, n, mirrored)}
