"""The launcher's command line: options, their checks, the parameters they resolve and the
nodes they start."""
from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any, Sequence

from quad_common import graph

from . import scenario
from .errors import EXIT_BAD_INPUT

PROG = 'launch.py'
#: The first line of --help (the launcher's purpose).
DESCRIPTION = ('Launch the quadrotor graph without ros2 launch: processes, one process, or no '
               'ROS at all.')
#: The recorder's parameters that ``--prepare`` writes (the launcher passes them itself).
RECORDER_PARAMS = 'recorder.yaml'
#: The node a --no-viz run leaves out, when the node table has it.
VISUALIZER = 'visualizer'


# --- arguments --------------------------------------------------------------------------------
class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (``launch.py: error: ...``) and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f'{self.prog}: error: {message} (see --help)\n')


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a number') from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f'{text!r}: allowed a finite number of seconds > 0')
    return value


def _domain_id(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not an integer') from None
    if not 0 <= value <= 232:
        raise argparse.ArgumentTypeError(f'{value}: allowed 0..232 (ROS 2 domain IDs; 0..101 '
                                         'are safe on Linux)')
    return value


def _out_folder(text: str) -> Path:
    """--out: a folder path; '' (which Path reads as '.') is refused."""
    if not text:
        raise argparse.ArgumentTypeError("'' is not a folder (an empty path would write "
                                         'into the current folder: give one, e.g. --out .)')
    return Path(text)


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(
        prog=PROG, description=DESCRIPTION,  # prog: 'quad-run' or 'launch.py'
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog='Exit codes: 0 done, 1 a node died or the run is incomplete, 2 bad input '
               '(parameters, arguments, paths, a full disk, a busy domain), 3 vehicle '
               'diverged, 4 timeout, 130 interrupted (SIGINT, SIGTERM, SIGHUP).')
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument('--in-process', action='store_true',
                      help='all nodes in this process on one executor')
    mode.add_argument('--no-ros', action='store_true',
                      help='plain Python loop over the same cores (no rclpy)')
    ap.add_argument('--scenario', default='paper',
                    help="scenario name (a file in quad_bringup's config folder, "
                         'share/quad_bringup/config when installed) or a YAML path')
    ap.add_argument('--params', action='append', default=[], metavar='FILE',
                    help='extra ROS 2 params YAML laid over the scenario (repeatable)')
    ap.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                    help='override one parameter for every node (typed as -p NAME:=VALUE)')
    ap.add_argument('--duration', type=float, help='simulated seconds (default: scenario)')
    ap.add_argument('--seed', type=int, help='wind seed (default: scenario)')
    ap.add_argument('--real-time-factor', type=float,
                    help='pace the plant (0 = as fast as possible)')
    ap.add_argument('--out', type=_out_folder,
                    help='output folder (default out/<scenario>-<time>)')
    ap.add_argument('--force', action='store_true',
                    help='replace the outputs of an earlier run in --out')
    ap.add_argument('--domain-id', type=_domain_id,
                    help='ROS_DOMAIN_ID (default: from the environment, else a free one)')
    ap.add_argument('--no-record', action='store_true', help='do not record a bag')
    ap.add_argument('--no-viz', action='store_true',
                    help=f"do not start the '{VISUALIZER}' node (if the graph has one)")
    ap.add_argument('--without', action='append', default=[], metavar='NODE',
                    help='start the graph without this lockstep node (repeatable): you start '
                         'its replacement; the run waits for it')
    ap.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap',
                    help='bag storage plugin (default mcap)')
    ap.add_argument('--timeout', type=_positive_seconds, default=600.0,
                    help='wall-clock limit of the run in seconds (default 600)')
    ap.add_argument('--allow-partial', action='store_true',
                    help='keep a run whose step topics do not hold exactly steps 0..N once '
                         '(a warning; metrics.json then says "partial": true)')
    ap.add_argument('--prepare', action='store_true',
                    help=f'only write parameters.yaml (every node) and {RECORDER_PARAMS} (the '
                         'recorder: bag path, run metadata, stop_after) into --out, for '
                         'starting the nodes yourself (ros2 run, docker compose); start nothing')
    ap.add_argument('--quiet', action='store_true', help='no progress or domain line')
    ap.add_argument('--dds', choices=('localhost', 'network'),
                    help='DDS transports of every node: localhost (the default, from '
                         'QUAD_DDS_PROFILE if set) = loopback UDP and shared memory only; '
                         'network = Fast DDS defaults, for a graph over several machines '
                         '(with ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET)')
    return ap


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    return build_parser().parse_args(argv)


def resolve_parameters(args: argparse.Namespace) -> tuple[dict, list[Path]]:
    """The validated parameters of every node and the files they came from."""
    files = [scenario.scenario_path(args.scenario)] + [Path(p) for p in args.params]
    for f in files:
        if not f.exists():
            raise scenario.ScenarioError(f'parameter file {f} does not exist')
        if not f.is_file():
            raise scenario.ScenarioError(f'parameter file {f} is not a file')
    overrides: dict[str, Any] = {}
    for item in args.set:
        name, value = scenario.parse_assignment(item)
        overrides[name] = value
    scenario.check_names(overrides, '--set')
    for option, name in (('duration', 'duration'), ('seed', 'seed'),
                         ('real_time_factor', 'real_time_factor')):
        value = getattr(args, option)
        if value is not None:
            overrides[name] = value
    return scenario.load(files, overrides), files


def graph_nodes(args: argparse.Namespace, record: bool) -> list[graph.NodeSpec]:
    """The nodes this launch starts, from the node table: sinks first (the recorder when
    ``record``, others unless skipped), then the lockstep nodes minus ``--without``."""
    skip = set(args.without)
    if args.no_viz:
        skip.add(VISUALIZER)
    if not record:
        skip.add(graph.RECORDER.name)
    sinks = [s for s in graph.NODES if not s.lockstep and s.name not in skip]
    return sinks + [s for s in graph.LOCKSTEP_NODES if s.name not in skip]


def check_without(names: Sequence[str], mode: str) -> None:
    """Every ``--without`` name is a lockstep node (one line otherwise)."""
    if names and mode == 'no-ros':
        raise scenario.ScenarioError('--without needs a graph: the multi-process or the '
                                     '--in-process mode')
    for name in names:
        if name in graph.GRAPH_NODES:
            continue
        if name == graph.RECORDER.name:
            raise scenario.ScenarioError('--without recorder: use --no-record')
        if name == VISUALIZER:
            raise scenario.ScenarioError(f'--without {VISUALIZER}: use --no-viz')
        raise scenario.ScenarioError(f"--without: unknown node '{name}'"
                                     f'{scenario.closest(name, graph.GRAPH_NODES)} '
                                     f'(lockstep nodes: {", ".join(graph.GRAPH_NODES)})')

