"""A registry of the implementations of one role (see ``interfaces``).

A role's package owns its registry and fills it at import, one line per implementation::

    POSITION_LAWS.register('pid', PidPositionLaw, PID_PARAMETERS, 'cascaded PID baseline')

The host node declares the parameters of every registered implementation (so a params file
may set all of them) and builds the selected one with ``registry.create(name, params)``; the
selector parameter's allowed values are the registry's names at validation time.  Tests may
register and unregister their own implementations (no package file is edited).  No ROS import.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Generic, Iterator, Mapping, Sequence, TypeVar

from .parameters import CrossCheck, ParamSpec

T = TypeVar('T')


class RegistryError(KeyError):
    """An unknown name, or a name or parameter registered twice."""

    def __str__(self) -> str:
        return str(self.args[0])


@dataclass(frozen=True)
class Entry(Generic[T]):
    """One implementation: how to build it and the parameters it reads beyond the host's."""

    name: str
    #: builds the implementation from its host's parameters (a metric: from the run context)
    factory: Callable[[Any], T]
    parameters: tuple[ParamSpec, ...]
    description: str
    checks: tuple[CrossCheck, ...] = ()
    #: what else the role records per entry (a metric: its unit and its sub-keys' units)
    extra: tuple[tuple[str, Any], ...] = ()

    def get(self, key: str, default: Any = None) -> Any:
        """One item of ``extra``."""
        return dict(self.extra).get(key, default)


class Names(Sequence[str]):
    """Live view of a registry's names: the ``choices`` of its selector parameter."""

    def __init__(self, registry: 'Registry[Any]') -> None:
        self._registry = registry

    def __getitem__(self, index):
        return self._registry.names()[index]

    def __iter__(self) -> Iterator[str]:
        return iter(self._registry.names())

    def __contains__(self, name: object) -> bool:
        return name in self._registry

    def __len__(self) -> int:
        return len(self._registry.names())

    def __repr__(self) -> str:
        return f'Names({self._registry.role!r})'


#: Changes of any registry so far (``generation``).
_changes = 0


def generation() -> int:
    """A number that changes whenever any registry gains or loses an entry: what was
    checked against the registries (a cached scenario file) is stale when it changed."""
    return _changes


class Registry(Generic[T]):
    """Named implementations of one role, in registration order."""

    def __init__(self, role: str, protocol: type | None = None) -> None:
        self.role = role
        self.protocol = protocol
        self._entries: dict[str, Entry[T]] = {}

    def register(self, name: str, factory: Callable[[Any], T],
                 parameters: Sequence[ParamSpec] = (), description: str = '',
                 checks: Sequence[CrossCheck] = (), extra: Mapping[str, Any] | None = None
                 ) -> None:
        """Add ``name`` with the parameters it reads beyond its host's (and their cross-checks);
        a parameter another entry declares too must be the same spec.  ``extra``: what else
        the role records per entry (``Entry.get``)."""
        if name in self._entries:
            raise RegistryError(f'{self.role} {name!r} is registered already')
        mine = {p.name: p for p in parameters}
        for other in self._entries.values():
            for p in other.parameters:
                if p.name in mine and mine[p.name] != p:
                    raise RegistryError(f'{self.role} {name!r}: parameter {p.name!r} is '
                                        f'declared differently by {other.name!r}')
        self._entries[name] = Entry(name, factory, tuple(parameters), description,
                                    tuple(checks), tuple((extra or {}).items()))
        _changed()

    def unregister(self, name: str) -> None:
        """Remove ``name`` (tests that register their own implementations clean up)."""
        if self._entries.pop(name, None) is not None:
            _changed()

    def names(self) -> tuple[str, ...]:
        return tuple(self._entries)

    def entry(self, name: str) -> Entry[T]:
        try:
            return self._entries[name]
        except KeyError:
            raise RegistryError(f'unknown {self.role} {name!r} (known: '
                                f'{", ".join(self._entries)})') from None

    def create(self, name: str, params: Mapping[str, Any]) -> T:
        """Build implementation ``name`` from the host's validated parameters."""
        obj = self.entry(name).factory(params)
        if self.protocol is not None and not isinstance(obj, self.protocol):
            raise RegistryError(f'{self.role} {name!r} does not implement '
                                f'{self.protocol.__name__}')
        return obj

    def parameter_specs(self) -> tuple[ParamSpec, ...]:
        """The parameters of every entry, each once, in registration order."""
        out: dict[str, ParamSpec] = {}
        for e in self._entries.values():
            for p in e.parameters:
                out.setdefault(p.name, p)
        return tuple(out.values())

    def selector(self, name: str, default: str, description: str) -> ParamSpec:
        """The string parameter that picks one entry; its allowed values follow the registry."""
        return ParamSpec(name, default, description, '', 'str', choices=Names(self))

    def checks(self) -> tuple[CrossCheck, ...]:
        """The cross-checks of every entry."""
        return tuple(c for e in self._entries.values() for c in e.checks)

    def __iter__(self) -> Iterator[Entry[T]]:
        return iter(list(self._entries.values()))

    def __contains__(self, name: object) -> bool:
        return name in self._entries


def _changed() -> None:
    global _changes
    _changes += 1
