"""Pure helpers of the benchmark (no ROS, no numpy): statistics, step times, restamping,
process-tree memory, ratios.  ``tests/test_bench_helpers.py`` checks them.

Everything here works on plain lists so that the benchmark's parent process (which only
starts, samples and reports) stays small, and so that the helpers can be tested without a
graph.
"""
from __future__ import annotations

import math
import os
import statistics
import struct
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

_TIME = struct.Struct('<iI')
#: Clock ticks per second of /proc/PID/stat times.
CLOCK_TICKS = os.sysconf('SC_CLK_TCK') if hasattr(os, 'sysconf') else 100
_F64 = struct.Struct('<d')
#: Byte offset of ``header.stamp`` (Odometry, WrenchStamped) and of ``clock``
#: (rosgraph_msgs/Clock): right after the 4-byte CDR encapsulation header.
STAMP_OFFSET = 4


# --- statistics -------------------------------------------------------------------------------
def spread(values: Iterable[float | None]) -> dict[str, float] | None:
    """Median, min and max of the finite values; None when there are none."""
    vals = [float(v) for v in values if v is not None and math.isfinite(v)]
    if not vals:
        return None
    return {'median': statistics.median(vals), 'min': min(vals), 'max': max(vals)}


def quantile(sorted_values: Sequence[float], q: float) -> float:
    """Linear-interpolated quantile ``q`` (0..1) of ascending ``sorted_values`` (numpy's
    default 'linear' method)."""
    if not sorted_values:
        raise ValueError('quantile of no values')
    if not 0.0 <= q <= 1.0:
        raise ValueError(f'quantile {q} outside 0..1')
    pos = q * (len(sorted_values) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(sorted_values) - 1)
    frac = pos - lo
    return sorted_values[lo] + (sorted_values[hi] - sorted_values[lo]) * frac


def distribution(samples: Sequence[float], scale: float = 1.0) -> dict[str, float] | None:
    """p50 / p90 / p99 / max / mean (times ``scale``) and the count; None for no samples."""
    if not samples:
        return None
    s = sorted(float(x) * scale for x in samples)
    return {'p50': quantile(s, 0.5), 'p90': quantile(s, 0.9), 'p99': quantile(s, 0.99),
            'max': s[-1], 'mean': sum(s) / len(s), 'count': len(s)}


# --- lockstep rounds from /clock arrival times --------------------------------------------------
def step_of_ns(ns: int, dt: float) -> int:
    """Step index of a /clock time in nanoseconds on the ``dt`` grid (nearest step)."""
    return int(round(ns / (dt * 1e9)))


def round_times(arrivals: Sequence[tuple[int, float]], last_step: int,
                burst_gap: float | None = None) -> dict[str, Any]:
    """Lockstep rounds from ``(step, perf_counter)`` pairs in arrival order.

    The run's own sequence is kept: from the first step that arrives, each next step once
    (any other arrival is counted as ``out_of_sequence``).  A round is the wall time from
    step ``k`` to step ``k + 1`` on /clock.  ``complete`` is true when the sequence reached
    ``last_step`` without a gap.  Times are seconds.

    A monitor that matches the /clock publisher after the run started gets the steps it
    missed all at once, from the publisher's transient-local history (only the last
    ``depth`` of them: then its first step is not 0).  With ``burst_gap``, a leading run of
    arrivals less than ``burst_gap`` apart is such a replay; ``late_join`` counts the steps
    before the first live arrival, the rounds start there, and ``first`` (the time of step
    0) and ``run_time`` are extrapolated from the live rounds at their mean.
    """
    times: list[float] = []
    k0: int | None = None
    skipped = 0
    for k, t in arrivals:
        if k0 is None:
            k0 = k
        if k == k0 + len(times):
            times.append(t)
        else:
            skipped += 1
    k0 = k0 or 0
    j = 0
    if burst_gap is not None:
        while j + 1 < len(times) and times[j + 1] - times[j] < burst_gap:
            j += 1
    replayed = j + 1 if j > 0 else 0
    late = k0 + replayed
    live = times[replayed:]
    rounds = [b - a for a, b in zip(live, live[1:])]
    first = live[0] if live else None
    if late and rounds:
        first = live[0] - late * (sum(rounds) / len(rounds))
    elif late:
        first = None
    return {'steps': k0 + len(times), 'first_step_seen': k0 if times else None,
            'complete': bool(times) and k0 + len(times) == last_step + 1,
            'out_of_sequence': skipped, 'late_join': late,
            'first': first, 'last': times[-1] if times else None,
            'run_time': (times[-1] - first) if first is not None and len(times) > 1 else None,
            'rounds': rounds}


def round_summary(rounds: Sequence[float]) -> dict[str, float] | None:
    """Distribution of the rounds in milliseconds, round 0 -> 1 left out (it may still wait
    for late discovery) and given on its own."""
    if len(rounds) < 2:
        return None
    out = distribution(rounds[1:], 1e3)
    assert out is not None
    out['first_ms'] = rounds[0] * 1e3
    return out


# --- pre-serialized messages, restamped per step ----------------------------------------------
def stamp_parts(k: int, dt: float) -> tuple[int, int]:
    """(sec, nanosec) of step ``k`` (nanoseconds rounded from ``k dt``, as the codecs do)."""
    ns = int(round(k * dt * 1e9))
    return ns // 1_000_000_000, ns % 1_000_000_000


def time_restamper(template: bytes, dt: float) -> Callable[[int], bytes]:
    """``f(k)``: ``template`` with its builtin_interfaces/Time at offset 4 set to step ``k``
    (Odometry, WrenchStamped, Clock)."""
    if len(template) < STAMP_OFFSET + _TIME.size:
        raise ValueError(f'a message of {len(template)} bytes has no time stamp')
    head, tail = template[:STAMP_OFFSET], template[STAMP_OFFSET + _TIME.size:]
    pack = _TIME.pack

    def restamp(k: int) -> bytes:
        return head + pack(*stamp_parts(k, dt)) + tail
    return restamp


def value_restamper(template: bytes, offset: int, dt: float) -> Callable[[int], bytes]:
    """``f(k)``: ``template`` with the float64 at ``offset`` set to ``k dt`` (element 0, the
    step time, of the graph's Float64MultiArray messages)."""
    if offset < STAMP_OFFSET or len(template) < offset + 8:
        raise ValueError(f'offset {offset} is outside the {len(template)}-byte message')
    head, tail = template[:offset], template[offset + 8:]
    pack = _F64.pack

    def restamp(k: int) -> bytes:
        return head + pack(k * dt) + tail
    return restamp


def constant(template: bytes) -> Callable[[int], bytes]:
    """``f(k)``: the same bytes every step (messages without a step stamp)."""
    return lambda _k: template


# --- process trees ----------------------------------------------------------------------------
def read_rss_kb(pid: int, proc: Path = Path('/proc')) -> int | None:
    """VmRSS of ``pid`` in kB; None when it is gone (or a zombie without memory)."""
    try:
        for line in (proc / str(pid) / 'status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        return None
    return None


def read_pss_kb(pid: int, proc: Path = Path('/proc')) -> int | None:
    """Proportional set size of ``pid`` in kB (shared pages split among the processes that
    map them, so a tree's sum counts a shared library once); None when it is gone."""
    try:
        for line in (proc / str(pid) / 'smaps_rollup').read_text().splitlines():
            if line.startswith('Pss:'):
                return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        return None
    return None


def cpu_seconds(pid: int, proc: Path = Path('/proc')) -> float | None:
    """User + system CPU time of ``pid`` so far (s), from /proc/PID/stat; None when gone."""
    try:
        text = (proc / str(pid) / 'stat').read_text()
        fields = text[text.rindex(')') + 2:].split()
        return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS
    except (OSError, ValueError, IndexError):
        return None


def process_name(pid: int, proc: Path = Path('/proc')) -> str:
    """A short name: the ``-m`` module or the script of a Python command line ('' when the
    command line cannot be read, e.g. of a zombie)."""
    try:
        argv = (proc / str(pid) / 'cmdline').read_bytes().split(b'\0')
    except OSError:
        return ''
    args = [a.decode(errors='replace') for a in argv if a]
    if '-m' in args and args.index('-m') + 1 < len(args):
        return args[args.index('-m') + 1].rsplit('.', 1)[-1]
    for i, a in enumerate(args):
        if a.endswith('.py'):
            name = Path(a).stem
            if name == 'floor' and i + 2 < len(args):
                return f'floor {args[i + 2]}'
            if name == 'worker' and i + 1 < len(args):
                return f'worker {args[i + 1]}'
            return name
    return Path(args[0]).name if args else ''


def children(pid: int, proc: Path = Path('/proc')) -> list[int]:
    """Direct children of ``pid`` (from every thread's ``children`` list)."""
    out: list[int] = []
    try:
        for task in (proc / str(pid) / 'task').iterdir():
            try:
                out += [int(c) for c in (task / 'children').read_text().split()]
            except (OSError, ValueError):
                continue
    except OSError:
        pass
    return out


def tree_rss_kb(root: int, proc: Path = Path('/proc')) -> dict[int, int]:
    """RSS (kB) of ``root`` and every descendant, by PID."""
    out: dict[int, int] = {}
    stack = [root]
    while stack:
        pid = stack.pop()
        if pid in out:
            continue
        rss = read_rss_kb(pid, proc)
        if rss is None:
            continue
        out[pid] = rss
        stack += children(pid, proc)
    return out


class TreePeak:
    """Peaks of a sampled process tree: of the summed RSS, of each process's RSS and of the
    summed PSS (sampled less often: reading smaps_rollup costs about 0.5 ms a process)."""

    def __init__(self) -> None:
        self.sum_kb = 0
        self.pss_sum_kb = 0
        self.by_pid: dict[int, int] = {}
        self.samples = 0

    def add_pss(self, pids: Iterable[int], proc: Path = Path('/proc')) -> None:
        values = [read_pss_kb(pid, proc) for pid in pids]
        self.pss_sum_kb = max(self.pss_sum_kb, sum(v for v in values if v is not None))

    def add(self, sample: Mapping[int, int]) -> None:
        self.samples += 1
        self.sum_kb = max(self.sum_kb, sum(sample.values()))
        for pid, kb in sample.items():
            if kb > self.by_pid.get(pid, 0):
                self.by_pid[pid] = kb

    @property
    def max_process_kb(self) -> int:
        return max(self.by_pid.values(), default=0)


# --- ratios and growth ------------------------------------------------------------------------
def ratio(a: float | None, b: float | None) -> float | None:
    """``a / b``, None when either is missing or ``b`` is not positive."""
    if a is None or b is None or not b > 0:
        return None
    return a / b


def paired_ratios(values: Sequence[float | None], floors: Sequence[float | None]
                  ) -> dict[str, float] | None:
    """Spread of ``values[i] / floors[i]`` (runs of one repeat are measured minutes apart,
    so pairing them cancels part of the machine's drift)."""
    return spread(ratio(v, f) for v, f in zip(values, floors))


def growth_per_step(peak_short_kb: float, peak_long_kb: float, steps_short: int,
                    steps_long: int) -> float:
    """Peak memory growth in bytes per step between a short and a long run."""
    if steps_long <= steps_short:
        raise ValueError('the long run must have more steps than the short one')
    return (peak_long_kb - peak_short_kb) * 1024.0 / (steps_long - steps_short)


def fmt_spread(s: Mapping[str, float] | None, fmt: str) -> str:
    """'median (min-max)', or 'n/a'."""
    if not s:
        return 'n/a'
    if s['min'] == s['max']:
        return format(s['median'], fmt)
    return f"{format(s['median'], fmt)} ({format(s['min'], fmt)}-{format(s['max'], fmt)})"
