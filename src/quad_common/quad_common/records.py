"""The run record: one table per step topic, the common currency of the runners, bags, metrics.

A ``RunRecord`` holds, for each step topic (by its ``Topic.key``), the step stamps (s) and an
``(n, k)`` float64 array whose columns are the topic's named step type's fields
(``RECORD_FIELDS``).  The no-ROS loop, the in-process collector and the bag reader all fill
it through a ``RecordBuilder`` from the very values the graph carries, and the metrics read
it, so every route gives the same numbers.  Rows are kept in flat typed arrays (8 bytes per
number), not as Python tuples.  No ROS import.
"""
from __future__ import annotations

import struct
from array import array
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from . import topics

#: Record columns by topic key.
#: Stamps of different topics are matched by their time key, integer microseconds.
TIME_KEYS_PER_SECOND = 1e6


def time_key(t: float) -> int:
    """The time key of a time ``t`` (s): ``round(t * 1e6)``, integer microseconds."""
    return round(t * TIME_KEYS_PER_SECOND)


def time_keys(stamps: Any) -> np.ndarray:
    """The time keys of stamps (s), as ``time_key`` of each: an int64 array."""
    return np.round(np.asarray(stamps, dtype=float) * TIME_KEYS_PER_SECOND).astype(np.int64)


RECORD_FIELDS: dict[str, tuple[str, ...]] = {t.key: t.fields for t in topics.STEP_TOPICS}


@dataclass
class RunRecord:
    """Per-topic stamps (s) and data rows; ``meta`` carries the scenario parameters."""

    stamps: dict[str, np.ndarray] = field(default_factory=dict)
    data: dict[str, np.ndarray] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    def column(self, topic: str, name: str) -> np.ndarray:
        """One named column of a topic's table."""
        return self.data[topic][:, RECORD_FIELDS[topic].index(name)]

    def columns(self, topic: str, names: Sequence[str]) -> np.ndarray:
        """Several named columns of a topic's table, as an (n, len(names)) array."""
        idx = [RECORD_FIELDS[topic].index(n) for n in names]
        return self.data[topic][:, idx]


class RecordBuilder:
    """Appends rows per topic into flat float64 arrays, then freezes them into a RunRecord."""

    def __init__(self, fields: dict[str, tuple[str, ...]] | None = None,
                 step: float | None = None) -> None:
        self.fields = dict(RECORD_FIELDS if fields is None else fields)
        #: the time step of ``step_appender`` (stamps ``k * step``)
        self.step = step
        self._stamps: dict[str, array] = {t: array('d') for t in self.fields}
        self._rows: dict[str, array] = {t: array('d') for t in self.fields}
        #: per topic, a row's floats as native float64 bytes: packing a tuple and appending
        #: the bytes is about 3x faster than ``array.extend`` of the tuple, element by element
        self._packers: dict[str, Callable[..., bytes]] = {
            t: struct.Struct(f'{len(f)}d').pack for t, f in self.fields.items()}
        #: topics whose steps so far are 0, 1, 2, ...: how many (their stamps are not stored)
        self._on_grid: dict[str, int] = {}
        #: topics filled by ``grid_rows``: one row per step 0, 1, 2, ..., stamps never stored
        self._grid_rows: set[str] = set()
        #: per topic, the first earlier topic with the same fields (the ground truth for the
        #: odometry): ``step_appender`` stores no row while the topic repeats that one's rows
        self._leaders: dict[str, str] = {}
        for i, (topic, names) in enumerate(self.fields.items()):
            leader = next((t for t in list(self.fields)[:i] if self.fields[t] == names), None)
            if leader is not None:
                self._leaders[topic] = leader
        #: topics on the grid whose rows so far are, byte for byte, their leader's first rows
        self._twinned: set[str] = set()

    def _stamped(self, topic: str) -> None:
        """Refuse a stamped appender on a ``grid_rows`` topic (its rows have no stamps)."""
        if topic in self._grid_rows:
            raise ValueError(f'{topic} is filled by grid_rows')

    def appender(self, topic: str):
        """A fast ``add(t, row)`` bound to one topic (for hot loops)."""
        self._stamped(topic)
        stamps, rows, pack = (self._stamps[topic].append, self._rows[topic].frombytes,
                              self._packers[topic])

        def add(t: float, row: Sequence[float]) -> None:
            stamps(t)
            rows(pack(*row))
        return add

    def step_appender(self, topic: str) -> Callable[[int, Iterable[float]], None]:
        """A fast ``add(k, row)`` of step ``k`` (stamp ``k * step``) bound to one topic.

        While the topic's steps are 0, 1, 2, ... (every complete run) its stamps are only
        counted, and ``build`` makes one array for all such topics: a reader holds 8 bytes of
        stamps per step, not 8 per topic and step.  The first other step writes the stamps
        out and continues as ``appender`` does; the stamps are the same floats either way.

        A topic with a leader (an earlier topic of the same fields) whose rows arrive, step by
        step, byte for byte equal to the leader's row of the same step (the identity sensor's
        odometry and the ground truth) stores none of them: the record shares the leader's.
        At the first row that differs, or arrives before the leader's, or leaves the grid, its
        rows so far are copied from the leader's and it continues on its own.
        """
        if self.step is None:
            raise ValueError('step_appender needs the builder made with step=dt')
        self._stamped(topic)
        step, on_grid, twinned = self.step, self._on_grid, self._twinned
        stamps, own, pack = self._stamps[topic], self._rows[topic], self._packers[topic]
        rows = own.frombytes
        leader = self._leaders.get(topic, '')
        leader_rows = self._rows[leader] if leader else array('d')
        width = len(self.fields[topic])
        if not len(stamps) and topic not in on_grid:
            on_grid[topic] = 0
            if leader and not len(own):
                twinned.add(topic)

        def add(k: int, row: Iterable[float]) -> None:
            if topic in twinned:
                shared = on_grid[topic]
                if k == shared and on_grid.get(leader, -1) > k:
                    packed = pack(*row)
                    if leader_rows[k * width:(k + 1) * width].tobytes() == packed:
                        on_grid[topic] = shared + 1
                        return
                twinned.discard(topic)
                own.extend(leader_rows[:shared * width])     # the rows it shared, now its own
            n = on_grid.get(topic)
            if n is not None:
                if k == n:
                    on_grid[topic] = n + 1
                    rows(pack(*row))
                    return
                del on_grid[topic]
                stamps.extend(i * step for i in range(n))
            stamps.append(k * step)
            rows(pack(*row))
        return add

    def grid_rows(self, topic: str) -> tuple[Callable[[bytes], None], Callable[..., bytes]]:
        """``(write, pack)`` of a topic whose rows are the steps 0, 1, 2, ... in order, with
        no gap (the no-ROS loop), which calls ``write(pack(*row))`` per step (no wrapper call
        in between): nothing but the row is stored per step, and ``build`` makes its stamps
        ``k * step`` from the row count (the same products as ``step_appender``'s)."""
        if self.step is None:
            raise ValueError('grid_rows needs the builder made with step=dt')
        if self.count(topic):
            raise ValueError(f'grid_rows: {topic} already has rows')
        self._on_grid.pop(topic, None)
        self._grid_rows.add(topic)
        return self._rows[topic].frombytes, self._packers[topic]

    def add(self, topic: str, t: float, row: Sequence[float]) -> None:
        self._stamped(topic)
        self._stamps[topic].append(t)
        self._rows[topic].frombytes(self._packers[topic](*row))

    def twinned(self, topic: str) -> bool:
        """Whether ``topic``'s rows so far are its leader's (none stored of its own)."""
        return topic in self._twinned

    def count(self, topic: str) -> int:
        if topic in self._grid_rows:
            return len(self._rows[topic]) // len(self.fields[topic])
        return self._on_grid.get(topic, 0) + len(self._stamps[topic])

    def build(self, meta: dict[str, Any] | None = None) -> RunRecord:
        """The record; the builder's buffers become its arrays without a copy (so the rows
        are held once, not twice, at the peak) and the builder starts empty again.  Stamps are
        read-only, and topics with equal stamps (every topic of a complete run) share one
        array: 8 bytes per step instead of 80.  A topic whose rows equal another's (the
        odometry of the identity sensor is the ground truth) shares that array too, read-only.

        An appender taken before ``build`` is bound to the handed-over buffers and raises
        ``BufferError`` if used after it (numpy holds them).
        """
        rec = RunRecord(meta=dict(meta or {}))
        distinct: list[np.ndarray] = []
        grids: dict[int, np.ndarray] = {}
        for topic, fields in self.fields.items():
            n = (len(self._rows[topic]) // len(fields) if topic in self._grid_rows
                 else self._on_grid.get(topic))
            if n is None:
                stamps = np.frombuffer(self._stamps[topic], dtype=float)
            else:   # k * step for k = 0 .. n - 1: the same products as step_appender's
                if n not in grids:
                    grids[n] = np.arange(n, dtype=float) * float(self.step or 0.0)
                stamps = grids[n]
            same = next((s for s in distinct if np.array_equal(s, stamps)), None)
            if same is None:
                stamps.flags.writeable = False
                distinct.append(stamps)
            rec.stamps[topic] = stamps if same is None else same
            if topic in self._twinned:   # the leader's first n rows, shared (read-only)
                rec.data[self._leaders[topic]].flags.writeable = False
                rows = rec.data[self._leaders[topic]][:n]
            else:
                rows = np.frombuffer(self._rows[topic], dtype=float).reshape(-1, len(fields))
            twin = next((d for d in rec.data.values() if np.array_equal(d, rows)), None)
            if twin is not None:   # e.g. the odometry of the identity sensor: the truth
                twin.flags.writeable = False
                rows = twin
            rec.data[topic] = rows
        self._stamps = {t: array('d') for t in self.fields}
        self._rows = {t: array('d') for t in self.fields}
        self._on_grid = {}
        self._grid_rows = set()
        self._twinned = set()
        return rec
