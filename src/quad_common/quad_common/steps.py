"""Which messages of a topic belong to the run: its own step sequence 0, 1, 2, ... once each.

In the lockstep every step topic has one publisher that publishes step ``k`` once, after step
``k - 1``, over a reliable in-order channel.  A sink (the recorder, the in-process collector,
a bag reader) that sees one topic's messages in arrival order therefore takes:

* step ``k == next``: the run's own message (accepted);
* the step just accepted again: byte-identical is a ``duplicate``; different bytes are a
  ``conflict`` (two publishers of one topic: the run cannot be trusted);
* an older step: ``stale`` (a late or replayed copy, never part of the run's flow);
* a step after the run's last one: ``out_of_range``;
* a later step ``k > next``: held (``ahead``).  The run's own message for a held step may
  still come (a foreign publisher ran ahead: the held copy is then ``superseded``); if it
  never does, the steps before the held ones were lost (a subscriber fell behind or joined
  late), and ``finish`` takes the held messages in order after the gap, which stays missing.

``completeness`` turns the sequences of all step topics into one verdict: every topic holds
exactly the steps ``0..last`` once, or a one-line reason naming the topics and step ranges.
An *optional* topic (one only sinks read: the observers' estimates) that was never published
is *absent*, listed as such and not a gap: a user's replacement node need not publish it.
Once published, a gap in it is an error like any other.  ``waited`` says which sequences a
sink holds its acknowledgement and its end for; ``absent_topics`` names the optional topics
that saw no message at all (the bag reader).  No ROS import.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Iterator, Mapping


def step_count(duration: float, dt: float) -> int:
    """The last step N of a run of ``duration`` s at ``dt``: ``round(duration / dt)`` (the
    run integrates N steps and publishes steps 0..N, N + 1 messages per step topic)."""
    return int(round(duration / dt))


#: Most messages held ahead of a topic's sequence (beyond: counted ``out_of_sequence``).
MAX_AHEAD = 1_000_000


def ranges(steps: Iterable[int]) -> str:
    """'3-5, 9' for {3, 4, 5, 9}; '' for none."""
    out: list[str] = []
    run: list[int] = []
    for k in sorted(set(steps)):
        if run and k == run[-1] + 1:
            run.append(k)
            continue
        if run:
            out.append(str(run[0]) if len(run) == 1 else f'{run[0]}-{run[-1]}')
        run = [k]
    if run:
        out.append(str(run[0]) if len(run) == 1 else f'{run[0]}-{run[-1]}')
    return ', '.join(out)


@dataclass
class StepSequence:
    """The accepted step sequence of one topic, fed in arrival order."""

    #: the run's last step, when known: later stamps are ``out_of_range``, never accepted
    last_step: int | None = None
    next: int = 0
    accepted: int = 0
    skipped: Counter = field(default_factory=Counter)
    conflicts: list[int] = field(default_factory=list)
    gaps: list[tuple[int, int]] = field(default_factory=list)   # (first, last) missing
    ahead: dict[int, tuple[bytes, Any]] = field(default_factory=dict)
    #: the newest step seen, in sequence or held ahead (-1: none).  One publisher delivers a
    #: topic in order, so once step k is seen every earlier step of it has arrived or was
    #: never sent: sinks acknowledge and finish on this, and a lost message becomes a gap
    #: named at the end instead of a run that waits for it for ever.
    newest: int = -1
    _last: bytes | None = None

    def offer(self, k: int, data: bytes, value: Any = None) -> bool:
        """True when step ``k`` (serialized as ``data``) is the run's next message."""
        nxt = self.next
        if self.last_step is not None and k > self.last_step:
            self.skipped['out_of_range'] += 1
            return False
        if k == nxt:
            self._take(k, data)
            held = self.ahead.pop(k, None)
            if held is not None:
                self.skipped['superseded'] += 1
            return True
        if k == nxt - 1:
            if self._last is not None and bytes(data) == self._last:
                self.skipped['duplicate'] += 1
            else:
                self.skipped['conflict'] += 1
                self.conflicts.append(k)
            return False
        if k < nxt:
            self.skipped['stale'] += 1
            return False
        if k in self.ahead:
            self.skipped['duplicate' if self.ahead[k][0] == bytes(data) else 'conflict'] += 1
            if self.ahead[k][0] != bytes(data):
                self.conflicts.append(k)
            return False
        if len(self.ahead) >= MAX_AHEAD:
            self.skipped['out_of_sequence'] += 1
            return False
        self.ahead[k] = (bytes(data), value)
        if k > self.newest:
            self.newest = k
        return False

    def _take(self, k: int, data: bytes) -> None:
        if k > self.next:
            self.gaps.append((self.next, k - 1))
        self.next = k + 1
        if k > self.newest:
            self.newest = k
        self.accepted += 1
        self._last = bytes(data)

    def finish(self) -> Iterator[tuple[int, Any]]:
        """The held messages whose own step never came, in step order, after their gaps."""
        for k in sorted(self.ahead):
            if k >= self.next:
                _, value = self.ahead[k]
                self._take(k, self.ahead[k][0])
                yield k, value
        self.ahead.clear()

    def reject(self, reason: str) -> None:
        """Count a message that could not even be read as a step (malformed, off the grid)."""
        self.skipped[reason] += 1

    @property
    def seen(self) -> int:
        """Messages offered or rejected so far, whatever became of them (0: none arrived)."""
        return self.accepted + sum(self.skipped.values()) + len(self.ahead)

    def missing(self, last_step: int) -> list[int]:
        """Steps of ``0..last_step`` not in the sequence."""
        out = [k for a, b in self.gaps for k in range(a, min(b, last_step) + 1)]
        out.extend(range(self.next, last_step + 1))
        return out


@dataclass(frozen=True)
class Completeness:
    """Verdict over every step topic: complete, or which steps are missing or repeated."""

    last_step: int
    missing: dict[str, str]           # topic -> step ranges not in the run's sequence
    conflicts: dict[str, str]         # topic -> steps with two different messages
    skipped: dict[str, dict[str, int]]
    #: optional topics that no message was ever read from (not part of this run)
    absent: tuple[str, ...] = ()

    @property
    def complete(self) -> bool:
        return not self.missing and not self.conflicts

    def reason(self) -> str:
        """One line naming each incomplete topic with its missing or conflicting steps."""
        parts = [f'{t}: missing steps {r}' for t, r in self.missing.items()]
        parts += [f'{t}: two different messages for steps {r} (a second publisher?)'
                  for t, r in self.conflicts.items()]
        return (f'the run is incomplete (expected steps 0-{self.last_step} once on every step '
                f'topic): ' + '; '.join(parts))

    def as_dict(self) -> dict:
        return {'complete': self.complete, 'last_step': self.last_step,
                'missing': dict(self.missing), 'conflicts': dict(self.conflicts),
                'skipped': {t: dict(c) for t, c in self.skipped.items() if c},
                'absent': list(self.absent)}


def absent_topics(sequences: Mapping[str, StepSequence], optional: Iterable[str]) -> list[str]:
    """The topics of ``optional`` (names of ``graph.optional_topics``) of which not one message
    arrived, sorted: absent from the run (a replacement node publishes none), not a gap.  A
    topic without a sequence (not subscribed, not in the bag) is absent too."""
    return sorted(n for n in set(optional) if n not in sequences or not sequences[n].seen)


def never_published(seq: StepSequence) -> bool:
    """No message of the topic was ever seen (not even one that was then rejected)."""
    return seq.newest < 0 and not seq.accepted and not sum(seq.skipped.values())


def waited(sequences: Mapping[str, StepSequence], optional: Iterable[str] = (),
           live: Callable[[str], bool] | None = None) -> list[StepSequence]:
    """The sequences a sink acknowledges and ends on: every required topic, and each optional
    one while it has a publisher (``live``; without it: once it has delivered a step).  An
    optional topic nobody publishes is absent and holds nothing; one whose publisher stops
    is a gap named at the end, not a run held up for ever."""
    optional = set(optional)
    out = []
    for name, seq in sequences.items():
        if name in optional and not (live(name) if live is not None else seq.newest >= 0):
            continue
        out.append(seq)
    return out


def completeness(sequences: Mapping[str, StepSequence], last_step: int,
                 optional: Iterable[str] = ()) -> Completeness:
    """Check that every topic's accepted sequence is exactly ``0..last_step``; an optional
    topic never published is absent instead."""
    missing, conflicts = {}, {}
    optional = set(optional)
    absent = tuple(sorted(t for t in sequences
                          if t in optional and never_published(sequences[t])))
    for topic, seq in sequences.items():
        if topic in absent:
            continue
        gone = seq.missing(last_step)
        if gone:
            missing[topic] = ranges(gone)
        if seq.conflicts:
            conflicts[topic] = ranges(seq.conflicts)
    return Completeness(last_step, missing, conflicts,
                        {t: dict(s.skipped) for t, s in sequences.items()}, absent)
