"""The ``main`` every node shares: init, construct, spin, exit code, clean shutdown (rclpy).

Exit codes (``quad_common.exit_codes``): 0 the run ended, or SIGINT / SIGTERM / SIGHUP (a quiet
exit: the signal sets a flag that the spin loop checks, so nothing is interrupted inside a
callback); 2 invalid parameters or a domain that already holds another graph (one line on
stderr); 3 the vehicle diverged; 1 any other failure the node reported (e.g. conflicting
messages on an input).  After its last step, or its failure, a node waits until every
subscriber has acknowledged what it published (so the recorder gets the last messages)
before it exits; with ``keep_alive`` it stays up, idle and silent, instead.

Started by the launcher (``QUAD_PARENT_PID`` in the environment), a node also exits when its
launcher is gone (the launcher sets PR_SET_PDEATHSIG too; this is the check for the case
that signal cannot cover).  ``--help`` prints the node's usage and parameters and exits 0
without starting anything.  The executor is ``QUAD_EXECUTOR`` (``events``, the default, or
``single``); the events executor is driven by ``spin_once(timeout)`` because its ``spin()``
busy-waits at 100 % of a core in the Jazzy wheels.  Before ``rclpy.init`` the DDS profile of
the graph is selected (``quad_ros.dds_profile``: loopback UDP and shared memory only, unless
``QUAD_DDS_PROFILE=network``), so a node started alone (``ros2 run``) stays on this machine.
"""
from __future__ import annotations

import os
import signal
import sys
import time
from typing import Any, Callable, Mapping, Protocol, Sequence, runtime_checkable

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from quad_common import exit_codes, graph
from quad_common.exit_codes import STOP_SIGNALS
from quad_common.interfaces import CoreError

from .dds_profile import apply_localhost_profile
from .ros_params import InvalidParametersExit

#: Seconds a node waits at most for its subscribers' acknowledgements before it exits.
ACK_TIMEOUT = 5.0


@runtime_checkable
class RunnableNode(Protocol):
    """What ``run_node`` reads of the node it runs (``RunState`` holds the defaults)."""

    #: the node's run has ended (its last step, or its failure): ``run_node`` stops spinning
    finished: bool
    #: why the run failed (printed as 'name: failure'), None while it has not
    failure: str | None
    #: the exit code of that failure
    failure_code: int
    #: the node's validated parameters (``keep_alive``: stay up, idle, after the run)
    params: Mapping[str, Any]

    def output_publishers(self) -> list[Any]:
        """The publishers whose subscribers' acknowledgements the exit waits for."""
        ...

    def close(self) -> None:
        """Release what the node holds (files, timers) before it is destroyed."""
        ...


class RunState:
    """Defaults of ``RunnableNode`` for an rclpy node: not finished, no failure, waits for
    the acknowledgements of every publisher, nothing to close."""

    finished: bool = False
    failure: str | None = None
    failure_code: int = exit_codes.FAILED
    params: Mapping[str, Any] = {}

    def output_publishers(self) -> list[Any]:
        """Every publisher of the node (rclpy's ``Node.publishers``)."""
        return list(self.publishers)        # type: ignore[attr-defined]

    def close(self) -> None:
        """Nothing to release."""


def checked_node(node: Any, name: str) -> RunnableNode:
    """``node`` when it keeps ``RunnableNode``, else ``CoreError`` in one line."""
    if not isinstance(node, RunnableNode):
        members = ('finished', 'failure', 'failure_code', 'params', 'output_publishers',
                   'close')
        missing = [m for m in members if not hasattr(node, m)]
        raise CoreError(f'{type(node).__qualname__} lacks {", ".join(missing)} of '
                        'quad_ros.node_main.RunnableNode (derive from RunState)')
    return node


def make_executor(kind: str | None = None, context: Any = None):
    """An executor for one process: 'events' (rclpy.experimental) or 'single'."""
    kind = kind or os.environ.get('QUAD_EXECUTOR', 'events')
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    if kind == 'single':
        return SingleThreadedExecutor(context=context)
    raise ValueError(f"unknown executor {kind!r} (allowed 'events', 'single')")


#: Events handled between two checks of ``done`` and ``tick`` (about one lockstep round:
#: the graph delivers ~30 events per step, so the checks cost once per round, not per event).
EVENTS_PER_CHECK = 16


def spin_until(executor: Any, done: Callable[[], bool], timeout: float,
               tick: Callable[[], None] | None = None) -> bool:
    """Spin ``executor`` until ``done()``; False on wall-clock ``timeout``.

    After one event (waiting up to 50 ms for it) the ones already queued are handled
    without waiting, up to ``EVENTS_PER_CHECK``, before ``done`` is asked again.
    """
    deadline = time.monotonic() + timeout
    spin_once = executor.spin_once
    more = range(EVENTS_PER_CHECK - 1)
    while not done():
        if time.monotonic() > deadline:
            return False
        spin_once(timeout_sec=0.05)
        for _ in more:
            spin_once(timeout_sec=0.0)
        if tick is not None:
            tick()
    return True


class StopFlag:
    """Set by the stop signals; checked between ``spin_once`` calls."""

    def __init__(self) -> None:
        self.signal: int | None = None

    def __call__(self, signum: int, frame: Any) -> None:  # noqa: ARG002
        self.signal = signum

    def __bool__(self) -> bool:
        return self.signal is not None

    def install(self) -> dict[int, Any]:
        """Install for every stop signal; returns the previous handlers."""
        return {s: signal.signal(s, self) for s in STOP_SIGNALS}


def parent_gone() -> bool:
    """True when the launcher that started this process (``QUAD_PARENT_PID``) is gone."""
    parent = os.environ.get('QUAD_PARENT_PID')
    return parent is not None and parent != '' and os.getppid() != int(parent)


def node_usage(name: str) -> str:
    """``--help`` text of node ``name``: what it does and its parameters."""
    spec = graph.node(name)
    lines = [f'usage: {spec.executable} [--ros-args -r __ns:=/quad -p NAME:=VALUE ... '
             '--params-file FILE]', '', f'{spec.name}: {spec.description}.', '',
             'parameters:']
    for p in graph.parameter_specs(name):
        unit = f' [{p.unit}]' if p.unit else ''
        lines.append(f'  {p.name} (default {p.default!r}{unit}): {p.description}; allowed '
                     f'{p.allowed()}')
    return '\n'.join(lines)


def wants_help(args: Sequence[str] | None) -> bool:
    """``--help`` / ``-h`` before any ``--ros-args``."""
    argv = list(sys.argv[1:] if args is None else args)
    if '--ros-args' in argv:
        argv = argv[:argv.index('--ros-args')]
    return '--help' in argv or '-h' in argv


def wait_for_acks(node: RunnableNode, timeout: float = ACK_TIMEOUT) -> bool:
    """Wait until every subscriber acknowledged every message of ``node``'s output
    publishers (a lockstep node's outputs; by default every publisher of the node)."""
    publishers = node.output_publishers()
    deadline = time.monotonic() + timeout
    ok = True
    for pub in publishers:
        left = max(deadline - time.monotonic(), 0.0)
        ok = pub.wait_for_all_acked(Duration(seconds=left)) and ok
    return ok


def spin_while(executor: Any, busy: Callable[[], bool], stop: StopFlag, context: Any = None,
               period: float = 0.1) -> None:
    """Spin while ``busy()`` and not stopped, the context is up and the parent lives."""
    last_parent_check = 0.0
    while busy() and not stop and rclpy.ok(context=context):
        executor.spin_once(timeout_sec=period)
        now = time.monotonic()
        if now - last_parent_check > 0.5:
            last_parent_check = now
            if parent_gone():
                return


def run_node(factory: Callable[[], Any], name: str, args: list[str] | None = None, *,
             ended: Callable[[Any], bool] | None = None,
             settle: Callable[[Any, Any], None] | None = None) -> int:
    """Construct the node with ``factory`` and spin it until its run ends or a stop signal.

    The node keeps ``RunnableNode``; one that does not, or whose lockstep core does not keep
    ``quad_common.interfaces.LockstepCore``, is refused in one line (exit code 2).
    ``ended(node)``: when the spin stops (default ``node.finished``); ``settle(executor,
    node)``: called once the spin stopped, also after a stop signal, before the node's
    failure line (the recorder writes what was delivered and closes its bag there)."""
    if wants_help(args):
        print(node_usage(name))
        return exit_codes.OK
    stop = StopFlag()
    previous = stop.install()
    apply_localhost_profile()  # before rclpy.init: it reads the discovery range
    node = None
    code = exit_codes.OK
    executor = None
    try:
        try:
            rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        except Exception as err:  # unparsable --ros-args: one line, no traceback
            print(f'{name}: error: {" ".join(str(err).split())}', file=sys.stderr)
            return exit_codes.BAD_INPUT
        executor = make_executor()
        try:
            node = factory()
            run = checked_node(node, name)
            executor.add_node(node)
            until = ended or (lambda n: n.finished)
            spin_while(executor, lambda: not until(run), stop)
            if settle is not None:
                settle(executor, run)
            if stop:
                return exit_codes.OK
            if run.failure is not None:
                try:
                    print(f'{name}: {run.failure}', file=sys.stderr)
                except OSError:  # stderr may be a log file on a full disk
                    pass
                code = run.failure_code
            wait_for_acks(run)
            if code == exit_codes.OK and run.params.get('keep_alive'):
                spin_while(executor, lambda: True, stop)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        except CoreError as exc:        # a node or core that does not keep its contract
            print(f'{name}: {exc}', file=sys.stderr)
            code = exit_codes.BAD_INPUT
        except SystemExit as exc:
            if not isinstance(exc, InvalidParametersExit):  # that one is logged already
                print(f'{name}: {exc}', file=sys.stderr)
            code = exc.code if isinstance(exc.code, int) else exit_codes.BAD_INPUT
    finally:
        if isinstance(node, RunnableNode):
            node.close()
        if node is not None:
            if executor is not None:
                executor.remove_node(node)
            node.destroy_node()
        if executor is not None:
            executor.shutdown()
        rclpy.try_shutdown()
        for s, h in previous.items():
            signal.signal(s, h)
    return code
