"""The three modes of a run: the plain loop (no ROS), every node on one executor, one process
per node; each returns the run's ``RunRecord`` (read back from the bag when there is one)."""
from __future__ import annotations

import json
import os
import re
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

from quad_common import graph, topics
from quad_common.records import RunRecord
from quad_common.steps import step_count
from quad_common.topics import NAMESPACE

from . import scenario
from .errors import EXIT_BAD_INPUT, EXIT_DIVERGED, EXIT_NODE_DIED, EXIT_TIMEOUT, LaunchError
from .processes import INTERRUPTS, ProcessGroup, _environment, child_pythonpath

if TYPE_CHECKING:   # quad_ros imports rclpy, which the no-ROS mode never loads
    from quad_ros.node_main import RunnableNode


# --- modes ------------------------------------------------------------------------------------
def run_no_ros(params: dict) -> RunRecord:
    from . import loop
    rec = loop.run(params)
    failure = rec.meta['run'].get('failure')
    if failure:
        rec.meta['failure'] = f'plant: {failure}'
    return rec


def _recorder_overrides(bag: Path | None, storage: str, params: dict, run_info: dict,
                        last_step_time: float) -> dict[str, Any]:
    return {'bag_path': str(bag), 'storage': storage,
            'metadata_json': json.dumps(scenario.flat(params)),
            'run_json': json.dumps(run_info), 'stop_after': last_step_time,
            'time_step': params['plant']['time_step'],
            'startup_timeout': params['plant']['startup_timeout']}


def _node_cli(params_file: Path) -> list[str]:
    return ['--ros-args', '-r', f'__ns:=/{NAMESPACE}', '--params-file', str(params_file)]


def _failure_step(failure: str | None) -> int | None:
    """F of 'vehicle diverged at step F': steps 0..F-1 ran."""
    m = re.search(r'at step (\d+)', failure or '')
    return int(m.group(1)) if m else None


def _bag_record(bag: Path, failure: str | None = None) -> RunRecord:
    """The run as recorded: the bag read back (so the metrics are those of the bag); a run
    that failed at step F is checked against steps 0..F-1."""
    from quad_recording.bag_reader import BagError, read_bag
    step = _failure_step(failure)
    try:
        return read_bag(bag, last_step=step - 1 if step else None)
    except BagError as err:  # one line, with the failure that ended the run if any
        if failure:
            raise LaunchError(f'{failure}; the bag cannot be read back: {err}',
                              EXIT_DIVERGED) from None
        raise LaunchError(f'the bag cannot be read back: {err}', EXIT_NODE_DIED) from None


def collector_done(collector: Any) -> bool:
    """Every step topic has seen the run's last step, in sequence or held after a gap: all
    that will come has come (each topic is one in-order reliable stream), so the run is over
    and the verdict can name what is missing instead of waiting for it until the timeout."""
    last = collector.last_step
    return all(s.next > last or last in s.ahead for s in collector.waited())


def _collector_record(collector: Any, failure: str | None) -> RunRecord:
    """The collector's record with its verdict on the run's steps (0..N, or 0..F-1)."""
    step = _failure_step(failure)
    rec = collector.record()
    report = collector.report(step - 1 if step else None)
    rec.meta['completeness'] = report.as_dict()
    # the metric of that name reads it: resolved names, as the bag reader gives them
    rec.meta['absent_topics'] = sorted(topics.resolved(topics.BY_KEY[key])
                                       for key in report.absent)
    return rec


def _refusals(nodes: Sequence[RunnableNode]) -> list[str]:
    """'name: reason' of every node that refused to start (failure code 2, as run_node's
    line): a lockstep node sets it before its first step only."""
    return [f'{n.get_name()}: {n.failure}' for n in nodes
            if n.failure and n.failure_code == EXIT_BAD_INPUT]


def run_in_process(params: dict, params_file: Path, bag: Path | None, storage: str,
                   domain_id: int, run_info: dict, progress: Any, timeout: float,
                   nodes_to_start: Sequence[graph.NodeSpec] | None = None) -> RunRecord:
    """All nodes on one executor; with a bag, the record is read back from it."""
    import rclpy
    from rclpy.context import Context
    from rclpy.parameter import Parameter
    from rclpy.signals import SignalHandlerOptions

    from quad_ros.node_main import make_executor, spin_until

    from . import inprocess

    specs = list(nodes_to_start) if nodes_to_start is not None else list(graph.NODES)
    names = [s.name for s in specs]
    dt = params['plant']['time_step']
    last = step_count(params['plant']['duration'], dt)
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
    nodes: list = []
    executor = None
    recorder = collector = plant = None
    write_failure = False
    try:
        nodes = inprocess.build_nodes(str(params_file), ctx,
                                      [n for n in graph.GRAPH_NODES if n in names])
        plant = next((n for n in nodes if n.get_name() == graph.PLANT.name), None)
        for spec in specs:
            if spec.lockstep:
                continue
            if spec.name == graph.RECORDER.name:
                if bag is None:
                    continue
                from quad_recording.recorder_node import RecorderNode
                over = _recorder_overrides(bag, storage, params, run_info, last * dt)
                recorder = RecorderNode(context=ctx, namespace=NAMESPACE,
                                        parameter_overrides=[Parameter(k, value=v)
                                                             for k, v in over.items()])
                nodes.append(recorder)
            else:
                nodes.append(graph.import_object(spec.node_class)(
                    context=ctx, cli_args=_node_cli(params_file)))
        if recorder is not None:
            monitor = inprocess.ClockMonitor(dt, last, context=ctx)
            nodes.append(monitor)
            finished = lambda: recorder.finished  # noqa: E731
        else:
            monitor = collector = inprocess.Collector(last, dt, context=ctx)
            nodes.append(collector)
            finished = lambda: collector_done(collector)  # noqa: E731
        executor = make_executor(context=ctx)
        for n in nodes:
            executor.add_node(n)
        failed = lambda: plant is not None and plant.failure is not None  # noqa: E731
        unwritable = lambda: recorder is not None and recorder.write_failed  # noqa: E731
        ok = spin_until(executor, lambda: (failed() or finished() or unwritable()
                                           or bool(_refusals(nodes))),
                        timeout, lambda: progress.show(monitor.sim_time))
        write_failure = unwritable()   # raised once the recorder has closed the bag
        refusals = [] if write_failure else _refusals(nodes)
        if refusals:   # refused to start (a busy domain): the first node's one line
            raise LaunchError(refusals[0], EXIT_BAD_INPUT, refused=True)
        if not ok and not write_failure:
            raise LaunchError(f'timeout: the run did not reach its end within {timeout:g} s '
                              f'(simulated time {monitor.sim_time:.2f} s)', EXIT_TIMEOUT)
        if failed() and not write_failure:
            # steps 0 .. ran - 1 were published, the last ones maybe not delivered yet
            ran = plant.expected_step
            if recorder is not None:
                arrived = lambda: all(  # noqa: E731
                    q.next >= ran for q in recorder.sequences.values())
            else:
                arrived = lambda: collector.steps_done() >= ran  # noqa: E731
            spin_until(executor, arrived, 5.0)
    finally:
        with INTERRUPTS.deferred():
            for n in nodes:
                n.close()
            if executor is not None:
                executor.shutdown()
            for n in nodes:
                n.destroy_node()
            rclpy.shutdown(context=ctx)
    if write_failure and recorder is not None:
        # the bag could not be written (a full disk): one line naming the file and what the
        # closed bag holds; the graph is stopped, nothing removed
        raise LaunchError(f'recorder: {recorder.failure_line()}', EXIT_BAD_INPUT)
    failure = f'plant: {plant.failure}' if plant is not None and plant.failure else None
    rec = _collector_record(collector, failure) if collector is not None else \
        _bag_record(bag, failure)
    if failure:
        rec.meta['failure'] = failure
    return rec


#: How often the launcher checks its children (s): often enough to notice a dead node within
#: a fraction of a second, rarely enough to cost nothing next to the DDS traffic.
POLL_PERIOD = 0.2


def run_processes(params: dict, params_file: Path, bag: Path | None, storage: str,
                  domain_id: int, run_info: dict, progress: Any, timeout: float,
                  log_dir: Path, nodes_to_start: Sequence[graph.NodeSpec] | None = None,
                  keep_fds: Sequence[int] = ()) -> RunRecord:
    """One OS process per node; with a bag, the record is read back from it."""
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    from quad_ros.node_main import make_executor

    from . import inprocess

    specs = list(nodes_to_start) if nodes_to_start is not None else list(graph.NODES)
    if bag is None:
        specs = [s for s in specs if s.name != graph.RECORDER.name]
    dt = params['plant']['time_step']
    last = step_count(params['plant']['duration'], dt)
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), PYTHONUNBUFFERED='1',
               QUAD_PARENT_PID=str(os.getpid()), PYTHONPATH=child_pythonpath())
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    # rcl's log file of every process of the run (each node, this launcher) goes with the
    # run, not into ~/.ros/log, unless the user chose a folder (ROS_LOG_DIR)
    env.setdefault('ROS_LOG_DIR', str(log_dir / 'ros'))
    group = ProcessGroup(log_dir, env, keep_fds)
    ctx = Context()
    with _environment(ROS_LOG_DIR=env['ROS_LOG_DIR']):   # rcl reads it at its first init
        rclpy.init(context=ctx, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
    collector = None if bag is not None else inprocess.Collector(last, dt, context=ctx)
    clock = inprocess.ClockMonitor(dt, last, context=ctx)
    monitor = collector or clock
    executor = make_executor(context=ctx)
    for n in (clock, collector):
        if n is not None:
            executor.add_node(n)
    failure = None
    alive: list[tuple[str, int]] = []
    try:
        for spec in specs:
            if spec.name == graph.RECORDER.name:
                over = _recorder_overrides(bag, storage, params, run_info, last * dt)
                group.start(spec.name, spec.module, _quote_params(over))
            else:
                group.start(spec.name, spec.module, ['--params-file', str(params_file)])
        deadline = time.monotonic() + timeout
        next_poll = 0.0
        while True:
            executor.spin_once(timeout_sec=0.05)
            now = time.monotonic()
            if now < next_poll:
                continue
            next_poll = now + POLL_PERIOD
            progress.show(monitor.sim_time)
            codes = {n: p.poll() for n, p in group.procs.items()}
            if (collector_done(collector) if collector is not None
                    else codes.get('recorder') == 0):
                break
            failed = [(n, c) for n, c in codes.items() if c not in (None, 0)]
            quit_early = [n for n, c in codes.items() if c == 0 and n != 'recorder']
            if quit_early and not failed and clock.next <= last:
                # a node that ends at the run's end may exit 0 a moment before its last
                # /clock reaches us: look again before calling it an early exit
                end = time.monotonic() + 1.0
                while clock.next <= last and time.monotonic() < end:
                    executor.spin_once(timeout_sec=0.05)
                if clock.next <= last:
                    name = quit_early[0]
                    raise LaunchError(f"node '{name}' exited (code 0) before the run's end, "
                                      f'at simulated time {clock.sim_time:.2f} s; its last log '
                                      f'lines:\n{group.tail(name)}', EXIT_NODE_DIED)
            if failed:
                name, code = failed[0]
                if name == 'plant' and code == EXIT_DIVERGED:
                    line = group.last_line('plant')  # run_node's 'plant: <failure>'
                    failure = line if line.startswith('plant: ') else 'plant: ' + line
                    if 'recorder' in group.procs:
                        _finish_recording_at(clock, executor, group, clock.sim_time)
                    break
                if name == graph.RECORDER.name and code == EXIT_BAD_INPUT and (
                        clock.next > 0 or 'cannot write' in group.last_line(name)):
                    # the bag could not be written (a full disk): the recorder's line says
                    # which file and what the bag holds; the graph is stopped, nothing removed
                    raise LaunchError(group.last_line(name) or (
                        f'recorder: exit code 2 while recording into {bag} (its log in '
                        f'{log_dir} says nothing: is the disk full?)'), EXIT_BAD_INPUT)
                if code == EXIT_BAD_INPUT:
                    # a node exits 2 only before its first step (bad parameters, a busy
                    # domain); /clock may be another graph's, so it does not tell
                    raise LaunchError(group.last_line(name) or f"node '{name}' refused to "
                                      'start (exit code 2)', EXIT_BAD_INPUT, refused=True)
                raise LaunchError(f"node '{name}' died with exit code {code}; its last log "
                                  f"lines:\n{group.tail(name)}", EXIT_NODE_DIED)
            if codes and all(c is not None for c in codes.values()):
                break  # everything ended: the completeness check says whether that is a run
            if now > deadline:
                raise LaunchError(f'timeout: the run did not reach its end within '
                                  f'{timeout:g} s (simulated time {monitor.sim_time:.2f} s)',
                                  EXIT_TIMEOUT)
    finally:
        with INTERRUPTS.deferred():
            alive = group.stop()
            executor.shutdown()
            for n in (clock, collector):
                if n is not None:
                    n.destroy_node()
            rclpy.shutdown(context=ctx)
        if alive:
            raise LaunchError('nodes still running after SIGINT, SIGTERM and SIGKILL: '
                              + ', '.join(f'{n} (pid {p})' for n, p in alive), EXIT_NODE_DIED)
    rec = _collector_record(collector, failure) if collector is not None else \
        _bag_record(bag, failure)
    if failure:
        rec.meta['failure'] = failure
    return rec


def _finish_recording_at(node: Any, executor: Any, group: 'ProcessGroup', t: float,
                         wait: float = 10.0) -> None:
    """Tell the recorder process the run ended at ``t`` and wait for it to close its bag."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    client = AsyncParameterClient(node, '/quad/recorder')
    deadline = time.monotonic() + wait
    if client.wait_for_services(timeout_sec=wait):
        future = client.set_parameters([Parameter('stop_after', value=float(t))])
        while not future.done() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
    recorder = group.procs['recorder']
    while recorder.poll() is None and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)


def _quote_params(values: dict[str, Any]) -> list[str]:
    """``-p name:=value`` arguments; strings are passed as YAML strings."""
    out = []
    for k, v in values.items():
        text = json.dumps(v)  # JSON is YAML: strings quoted, numbers plain
        out += ['-p', f'{k}:={text}']
    return out

