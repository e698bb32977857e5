"""Launch the quadrotor graph without ros2 launch: processes, one process, or no ROS at all.

``quad-run --scenario paper --seed 1 --out out/paper`` (or ``python ros2_ws/launch.py ...``)
starts each node of the node table as its own OS process (like ``ros2 launch``), or all nodes
on one executor (``--in-process``), or runs the plain loop over the same cores (``--no-ros``).
It waits for the simulated end time, stops every node (SIGINT, then SIGTERM, then SIGKILL, as
launch does), checks that the run holds exactly steps 0..N once on every step topic, and
writes under ``--out`` the resolved ``parameters.yaml``, the bag (graph modes), the time
series ``record.npz`` and ``metrics.json``/``metrics.md``.

Faults: a node that dies stops the run (exit 1, naming it with its last log lines); an
incomplete run is refused (exit 1) unless ``--allow-partial``; earlier results are never
overwritten (exit 2) unless ``--force`` (an incomplete run this launcher left is replaced:
``Outputs``), and no symlink inside ``--out`` is followed; a bag that cannot be written (a
full disk) stops the run with exit 2 and the recorder's line, the bag closed; every
output is written under a temporary name and renamed when complete; each child dies with the
launcher (PR_SET_PDEATHSIG); the default ROS domain is one no other launch of this user holds
(a lock file per domain, held by the launcher and its children).

Files outside --out: in the multi-process mode rcl's log file of each process goes to
``logs/ros`` (``ROS_LOG_DIR``, unless set); a one-process run leaves one in ``~/.ros/log``.
Fast DDS removes a participant's shared-memory segments (``/dev/shm/fastrtps_*``) when its
process ends cleanly; a process that is killed (SIGKILL) leaves them, and they are not cleaned
here: nothing ties a segment to its process safely while other graphs share the machine
(``fastdds shm clean``, from a ROS install, removes the ones of dead processes).
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Sequence

import yaml

from quad_common import graph, topics
from quad_common.hashing import parameter_hash
from quad_common.records import RunRecord
from quad_common.steps import step_count
from quad_common.topics import NAMESPACE
from quad_ros import dds_profile

from . import cli, scenario
from .cli import (  # noqa: F401 - the launcher's names, as before the split
    RECORDER_PARAMS,
    VISUALIZER,
    build_parser,
    check_without,
    graph_nodes,
    parse_args,
    resolve_parameters,
)
from .domains import (  # noqa: F401
    DOMAIN_RANGE,
    DOMAIN_RANGE_ENV,
    DomainLease,
    choose_domain,
    default_domain_id,
    runtime_dir,
)
from .errors import (  # noqa: F401
    EXIT_BAD_INPUT,
    EXIT_DIVERGED,
    EXIT_INCOMPLETE,
    EXIT_INTERRUPTED,
    EXIT_NODE_DIED,
    EXIT_TIMEOUT,
    LaunchError,
)
from .modes import (  # noqa: F401
    _bag_record,
    _node_cli,
    _recorder_overrides,
    collector_done,
    run_in_process,
    run_no_ros,
    run_processes,
)
from .outputs import (  # noqa: F401
    INCOMPLETE,
    INCOMPLETE_TAG,
    OUTPUTS,
    Outputs,
    load_record,
    save_record,
    write_atomic,
)
from .processes import INTERRUPTS, STOP_WAIT, ProcessGroup, child_pythonpath  # noqa: F401

#: The launcher's name in its lines: 'quad-run' or 'launch.py' (set by ``main``).
PROG = 'launch.py'


# --- progress ---------------------------------------------------------------------------------
class Progress:
    """One progress line: simulated time / end time and the real-time factor."""

    def __init__(self, end: float, quiet: bool) -> None:
        self.end, self.quiet = end, quiet
        self.start = time.monotonic()
        self._last = 0.0
        self._tty = sys.stderr.isatty()

    def show(self, sim_time: float, force: bool = False) -> None:
        now = time.monotonic()
        if self.quiet or (not force and now - self._last < (0.5 if self._tty else 5.0)):
            return
        self._last = now
        wall = max(now - self.start, 1e-9)
        line = f'sim {sim_time:7.2f} / {self.end:.2f} s   real-time factor {sim_time / wall:6.1f}x'
        print(('\r' + line) if self._tty else line, end='' if self._tty else '\n',
              file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._tty and not self.quiet:
            print(file=sys.stderr)

    def note(self, line: str) -> None:
        if not self.quiet:
            print(f'{PROG}: {line}', file=sys.stderr, flush=True)


def _prepare_only(outputs: 'Outputs', params: dict, params_file: Path, run_info: dict,
                  storage: str) -> int:
    """--prepare: parameters.yaml and recorder.yaml for nodes started by hand; no run."""
    dt = params['plant']['time_step']
    last = step_count(params['plant']['duration'], dt)
    over = _recorder_overrides(outputs.out / 'bag', storage, params, run_info, last * dt)
    doc = {f'/{NAMESPACE}/{graph.RECORDER.name}': {'ros__parameters': over}}
    recorder_file = outputs.write_text(RECORDER_PARAMS, yaml.safe_dump(
        doc, sort_keys=True, width=float('inf')))   # one line per value: no folded JSON
    print(f'{PROG}: wrote {params_file} (every node) and {recorder_file} (the recorder, '
          f'bag {outputs.out / "bag"}); start each node with --ros-args -r __ns:=/{NAMESPACE} '
          '--params-file <file>')
    outputs.complete()
    return 0


def _waiting_note(progress: Progress, without: Sequence[str], params_file: Path,
                  domain_id: int) -> None:
    for name in without:
        spec = graph.node(name)
        progress.note(f"without {name}: the run waits for your replacement on domain "
                      f"{domain_id}, e.g. ROS_DOMAIN_ID={domain_id} python -m {spec.module} "
                      f"{' '.join(_node_cli(params_file))}")


# --- the verdict ------------------------------------------------------------------------------
def free_running_verdict(rec: RunRecord) -> None:
    """``sync: free``: the plant steps on its own pace and every other node publishes at its
    timer's ticks, so only the plant's topics hold every step; the steps another node's
    timer did not publish are counted in ``completeness['free_running_skipped']``, not
    gaps.  A gap in the plant's own topics stays one."""
    report = rec.meta.get('completeness')
    if not report:
        return
    plant = {topics.resolved(t) for t in graph.PLANT.all_outputs} | \
        {t.key for t in graph.PLANT.all_outputs}
    skipped = {t: r for t, r in report['missing'].items() if t not in plant}
    report['missing'] = {t: r for t, r in report['missing'].items() if t in plant}
    report['free_running_skipped'] = skipped
    report['complete'] = not report['missing'] and not report['conflicts']


def check_complete(rec: RunRecord, allow_partial: bool) -> str | None:
    """None for a complete run; the one-line reason (``Completeness.reason()``) otherwise,
    raised as LaunchError (exit 1) unless ``allow_partial``."""
    from quad_recording.bag_reader import IncompleteRun
    from quad_recording.bag_reader import check_complete as verdict
    try:
        verdict(rec)
    except IncompleteRun as err:
        if not allow_partial:
            raise LaunchError(f'{err} (keep the partial run with --allow-partial)',
                              EXIT_INCOMPLETE) from None
        return str(err)
    return None


def summary(metrics: dict, out: Path, mode: str) -> str:
    """One paragraph for the terminal; quantities a short run lacks print as 'n/a'."""
    def f(key: str, fmt: str = '.4f') -> str:
        v = metrics.get(key)
        return 'n/a' if v is None else format(v, fmt)
    partial = ' PARTIAL run (see metrics.json "incomplete").' if metrics.get('partial') else ''
    return (f"{metrics.get('scenario')} (seed {metrics.get('seed')}, {mode}): "
            f"{metrics.get('steps')} steps, {f('sim_time', '.2f')} s simulated in "
            f"{f('wall_time', '.2f')} s ({f('real_time_factor', '.1f')}x real time); 3-D RMSE "
            f"{f('rmse_3d')} m (after 5 s {f('rmse_3d_after_5s')} m, in the wind window "
            f"{f('rmse_3d_wind')} m, max there {f('max_error_wind')} m), max tilt "
            f"{f('max_tilt', '.3f')} rad, {metrics.get('saturation_steps')} saturated steps."
            f"{partial} Outputs in {out}/.")


def _error(message: str) -> None:
    print(f'{PROG}: error: {message}', file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    global PROG
    PROG = 'quad-run' if Path(sys.argv[0]).name == 'quad-run' else 'launch.py'
    cli.PROG = PROG   # the parser's name in its one-line errors
    args = parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    # the DDS profile, for this process (before rclpy.init) and the node processes it starts
    if args.dds is not None:
        os.environ[dds_profile.CHOICE_ENV] = args.dds
    dds_profile.apply_localhost_profile()
    mode = 'no-ros' if args.no_ros else ('in-process' if args.in_process else 'processes')
    try:
        check_without(args.without, mode)
        if args.prepare and mode != 'processes':
            raise scenario.ScenarioError('--prepare writes the files of a graph of node '
                                         'processes: not with --no-ros or --in-process')
        params, files = resolve_parameters(args)
    except scenario.ScenarioError as exc:
        _error(str(exc))
        return EXIT_BAD_INPUT
    name = Path(args.scenario).stem
    out = args.out or Path('out') / f"{name}-{time.strftime('%Y%m%d-%H%M%S')}"
    record_bag = not (args.no_record or args.no_ros)
    outputs = Outputs(out, args.force)
    lease: DomainLease | None = None
    progress = Progress(params['plant']['duration'], args.quiet)
    start = time.perf_counter()
    with INTERRUPTS.installed():
        try:
            outputs.check()
            if mode != 'no-ros' and not args.prepare:
                lease = choose_domain(args.domain_id, f'--out {out}')
            outputs.prepare()
            if outputs.replaced:
                progress.note(f'replacing the incomplete run left in {out} '
                              f'({", ".join(outputs.replaced)}; no metrics.json)')
            bag = out / 'bag' if record_bag else None
            # the recorder (or, without one, the collector) is matched before step 0 and
            # the plant waits for its acknowledgements: no step is lost to a slow sink
            params['plant']['wait_for_recorder'] = mode != 'no-ros'
            if args.without:
                # a replacement need not announce itself: step 0 waits for the others only
                # (the start-up gate still waits for one publisher on each plant input)
                others = [n for n in graph.GRAPH_NODES
                          if n != graph.PLANT.name and n not in args.without]
                params['plant']['start_after'] = ','.join(others) or 'none'
            params_file = outputs.write_text('parameters.yaml',
                                             scenario.params_file_text(params, NAMESPACE))
            run_info = {'scenario': name, 'seed': params['wind']['seed'], 'mode': mode,
                        'parameter_hash': parameter_hash(scenario.flat(params)),
                        'files': [str(f) for f in files]}
            if args.prepare:
                return _prepare_only(outputs, params, params_file, run_info, args.storage)
            if lease is not None:
                progress.note(lease.describe())
                _waiting_note(progress, args.without, params_file, lease.domain_id)
            specs = graph_nodes(args, bag is not None)
            if mode == 'no-ros':
                rec = run_no_ros(params)
            elif mode == 'in-process':
                rec = run_in_process(params, params_file, bag, args.storage, lease.domain_id,
                                     run_info, progress, args.timeout, specs)
            else:
                log_dir = outputs.mkdir('logs')
                rec = run_processes(params, params_file, bag, args.storage, lease.domain_id,
                                    run_info, progress, args.timeout, log_dir, specs,
                                    keep_fds=[lease.fd] if lease.fd is not None else [])
            wall = time.perf_counter() - start
            failure = rec.meta.get('failure')
            # a failed run (exit 3) is kept whatever its steps; the reason joins its line
            if params['plant']['sync'] == 'free':
                free_running_verdict(rec)
            partial = check_complete(rec, args.allow_partial or bool(failure))
            if failure and partial:
                rec.meta['failure'] = f'{failure}; {partial}'
            progress.show(rec.stamps['odometry'][-1] if len(rec.stamps.get('odometry', []))
                          else 0.0, force=True)
            progress.close()
            if partial and not failure:
                print(f'{PROG}: warning: {partial}; keeping the partial run (--allow-partial)',
                      file=sys.stderr)
            from quad_analysis.analyze import partial_fields
            from quad_analysis.metrics import compute_metrics
            run_info.update(wall_time=wall)
            rec.meta['run'] = {**rec.meta.get('run', {}), **run_info}
            outputs.write('record.npz', lambda f: save_record(rec, f))
            metrics = compute_metrics(rec, scenario.flat(params))
            metrics.update(partial_fields(rec))
            # optional topics (observer states) a replacement node did not publish
            report = rec.meta.get('completeness') or {}
            metrics['sync'] = params['plant']['sync']
            if 'free_running_skipped' in report:
                metrics['free_running_skipped'] = report['free_running_skipped']
            outputs.write_metrics(metrics)
            outputs.complete()
        except KeyboardInterrupt:
            progress.close()
            print(f'{PROG}: interrupted; every node stopped, bag (if any) closed in {out}',
                  file=sys.stderr)
            return EXIT_INTERRUPTED
        except LaunchError as exc:
            progress.close()
            if exc.refused:
                outputs.discard()
            _error(str(exc))
            return exc.code
        finally:
            outputs.release()
            if lease is not None:
                lease.release()
    if rec.meta.get('failure'):
        _error(rec.meta['failure'])
        return EXIT_DIVERGED
    print(summary(metrics, out, mode))
    return 0


if __name__ == '__main__':
    sys.exit(main())
