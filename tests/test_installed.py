"""Issue 12: the installed layout, as a ROS 2 user runs it, and every console script's --help.

``colcon build`` of ros2_ws into a temporary build/install base (once for the whole file):
every node of the node table is an executable where ``ros2 run`` looks, and the installed
plant answers on its topics; then, from another working
directory and in a clean environment that holds only what ``source install/setup.bash``
would set (PYTHONPATH = the install's site-packages, PATH = the install's executables,
AMENT_PREFIX_PATH = the install prefixes; no system ROS here, so the setup scripts themselves
are not sourced) and no source tree on PYTHONPATH, ``quad-run --scenario paper`` runs in
each mode and ``quad-sweep`` runs (and exits non-zero for a failed case).  The scenario
files come from ``share/quad_bringup/config`` through the ament index.

The venv's interpreter also holds editable installs of a checkout; they are found after
PYTHONPATH (setuptools' editable finders are appended to ``sys.meta_path``), and the test
checks that every project module resolves inside the install.
"""
from __future__ import annotations

import ast
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from launching import DOMAIN_RANGE, ROOT

from quad_bringup import loop, scenario
from quad_common import graph

VENV_BIN = Path(sys.executable).parent
#: every package of the workspace (a package.xml under src/)
PACKAGES = tuple(sorted(p.parent.name for p in (ROOT / 'src').glob('*/package.xml')))
#: Executables by package, from the node table (what ``ros2 run`` must find).
EXECUTABLES: dict[str, list[str]] = {}
for _spec in graph.NODES:
    EXECUTABLES.setdefault(_spec.package, []).append(_spec.executable)


@pytest.fixture(scope='module')
def install(tmp_path_factory) -> Path:
    colcon = shutil.which('colcon', path=str(VENV_BIN)) or shutil.which('colcon')
    assert colcon, 'colcon is a test dependency (requirements.txt)'
    base = tmp_path_factory.mktemp('colcon')
    env = dict(os.environ, PATH=f'{VENV_BIN}:{os.environ.get("PATH", "")}')
    res = subprocess.run([colcon, '--log-base', str(base / 'log'), 'build', '--build-base',
                          str(base / 'build'), '--install-base', str(base / 'install')],
                         cwd=ROOT / 'ros2_ws', env=env, capture_output=True, text=True,
                         timeout=900)
    assert res.returncode == 0, res.stdout + res.stderr
    return base / 'install'


def clean_env(install: Path) -> dict[str, str]:
    """What setup.bash would give (no system ROS underneath), and nothing of this session."""
    prefixes = sorted(install / p for p in PACKAGES)
    site = [str(s) for p in prefixes for s in p.glob('lib/python3*/site-packages')]
    bins = [str(d) for p in prefixes for d in (p / 'lib').glob('quad_*')] + \
        [str(p / 'bin') for p in prefixes if (p / 'bin').is_dir()]
    return {'HOME': os.environ.get('HOME', '/root'), 'LANG': 'C.UTF-8',
            'PATH': os.pathsep.join(bins + ['/usr/bin', '/bin']),
            'PYTHONPATH': os.pathsep.join(site),
            'AMENT_PREFIX_PATH': os.pathsep.join(str(p) for p in prefixes),
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', 'PYTHONUNBUFFERED': '1',
            'QUAD_DOMAIN_RANGE': f'{DOMAIN_RANGE[0]}-{DOMAIN_RANGE[1]}'}


def run(cmd, install: Path, cwd: Path, timeout: float = 180) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, env=clean_env(install), cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.ros
@pytest.mark.slow
def test_the_install_resolves_every_module_and_the_scenarios_inside_itself(install, tmp_path):
    code = ('import json, importlib; from quad_bringup import scenario; '
            f'print(json.dumps({{m: importlib.import_module(m).__file__ for m in {PACKAGES!r}}}'
            '), scenario.config_dir(), sep="\\n")')
    res = run([str(VENV_BIN / 'python'), '-c', code], install, tmp_path)
    assert res.returncode == 0, res.stderr
    files_line, config = res.stdout.strip().splitlines()
    for module, path in json.loads(files_line).items():
        assert Path(path).is_relative_to(install), (module, path)
    assert Path(config) == install / 'quad_bringup' / 'share' / 'quad_bringup' / 'config'
    assert sorted(p.stem for p in Path(config).glob('*.yaml')) == scenario.scenario_names()
    assert (Path(config) / 'presets' / 'drag.yaml').is_file()


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.parametrize('mode', [['--no-ros'], ['--in-process'], []],
                         ids=['no-ros', 'in-process', 'processes'])
def test_installed_quad_run_flies_the_paper_scenario_from_elsewhere(install, tmp_path, mode):
    res = run(['quad-run', '--scenario', 'paper', '--duration', '1', *mode, '--out', 'run'],
              install, tmp_path)
    assert res.returncode == 0, res.stdout + res.stderr
    metrics = json.loads((tmp_path / 'run' / 'metrics.json').read_text())
    ref = loop.run(scenario.load([scenario.scenario_path('paper')], {'duration': 1.0}))
    from quad_analysis.metrics import compute_metrics
    want = compute_metrics(ref, scenario.flat(scenario.load([scenario.scenario_path('paper')],
                                                            {'duration': 1.0})))
    assert metrics['steps'] == 100
    for key in ('rmse_3d', 'max_tilt', 'control_effort'):   # bit-identical in every mode
        assert metrics[key] == want[key], key
    assert json.loads((tmp_path / 'run' / 'metrics.json').read_text())['scenario'] == 'paper'


@pytest.mark.ros
@pytest.mark.slow
def test_installed_quad_sweep_runs_and_a_failed_case_exits_non_zero(install, tmp_path):
    base = ['quad-sweep', 'run', '--seeds', '1', '--w20', '0', '--workers', '1', '--quiet',
            '--set', 'duration=0.5']
    res = run([*base, '--controllers', 'eso_mpc', '--out', 'ok.parquet'], install, tmp_path)
    assert res.returncode == 0, res.stdout + res.stderr
    assert '(0 not ok)' in res.stdout
    res = run([*base, '--controllers', 'bad', '--define', 'bad={"mass": -1}', '--out',
               'bad.parquet'], install, tmp_path)
    assert res.returncode == 1, res.stdout + res.stderr
    assert '(1 not ok)' in res.stdout and 'not ok' in res.stderr


def console_scripts() -> list[tuple[str, str]]:
    """(name, 'module:function') of every console script of quad_bringup and quad_analysis,
    read from their setup.py."""
    out = []
    for pkg in ('quad_bringup', 'quad_analysis'):
        tree = ast.parse((ROOT / 'src' / pkg / 'setup.py').read_text())
        for node in ast.walk(tree):
            if not isinstance(node, ast.Dict):
                continue
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and key.value == 'console_scripts':
                    for item in ast.literal_eval(value):
                        name, target = (s.strip() for s in item.split('=', 1))
                        out.append((name, target))
    return out


#: subcommands that have their own --help
SUBCOMMANDS = {'quad-sweep': [[], ['run'], ['report']]}


def _help_cases():
    return [(name, target, sub) for name, target in console_scripts()
            for sub in SUBCOMMANDS.get(name, [[]])]


@pytest.mark.parametrize('name, target, sub', _help_cases(),
                         ids=[' '.join([n, *s]) for n, _, s in _help_cases()])
def test_every_console_script_answers_help_without_side_effects(tmp_path, name, target, sub):
    assert len(console_scripts()) >= 3   # quad-run, quad-sweep, quad-analyze
    module, func = target.split(':')
    code = f'import sys; from {module} import {func}; sys.exit({func}())'
    res = subprocess.run([sys.executable, '-c', code, *sub, '--help'], cwd=tmp_path,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith('usage: '), res.stdout[:200]
    assert list(tmp_path.iterdir()) == [], 'a --help left files behind'


@pytest.mark.ros
@pytest.mark.slow
def test_installed_console_scripts_answer_help(install, tmp_path):
    for name, _, sub in _help_cases():
        res = run([name, *sub, '--help'], install, tmp_path, timeout=60)
        assert res.returncode == 0 and res.stdout.startswith('usage: '), (name, res.stderr)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.ros
@pytest.mark.slow
def test_colcon_build_installs_every_executable_where_ros2_run_looks(install):
    for pkg, exes in EXECUTABLES.items():
        for exe in exes:
            path = install / pkg / 'lib' / pkg / exe
            assert path.is_file() and os.access(path, os.X_OK), path
        assert (install / pkg / 'share' / 'ament_index' / 'resource_index' / 'packages'
                / pkg).exists()


@pytest.mark.ros
@pytest.mark.slow
def test_installed_plant_runs_and_answers_on_its_topics(install, domain_id):
    """Start install/quad_sim/lib/quad_sim/plant as ros2 run would, next to a probe that
    stands in for the rest of the graph (publishers of control and wind, the plant's outputs'
    consumers); with start_after none the plant opens step 0 once they are matched."""
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.context import Context
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64MultiArray

    from quad_ros.qos import publisher_qos, subscription_qos

    site = sorted(install.glob('*/lib/python3*/site-packages'))
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), PYTHONUNBUFFERED='1',
               PYTHONPATH=os.pathsep.join(str(s) for s in site))
    exe = install / 'quad_sim' / 'lib' / 'quad_sim' / 'plant'
    proc = subprocess.Popen([str(exe), '--ros-args', '-r', '__ns:=/quad',
                             '-p', 'use_sim_time:=true', '-p', 'start_after:=none'], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    try:
        node = rclpy.create_node('probe', context=ctx)
        got: dict[str, object] = {}
        node.create_publisher(WrenchStamped, '/quad/control', publisher_qos())
        node.create_publisher(Float64MultiArray, '/quad/wind_velocity', publisher_qos())
        node.create_subscription(Odometry, '/quad/ground_truth/odometry', lambda m: None,
                                 subscription_qos())
        node.create_subscription(Odometry, '/quad/odometry', lambda m: None, subscription_qos())
        node.create_subscription(Odometry, '/quad/odometry',
                                 lambda m: got.setdefault('odom', m), subscription_qos())
        node.create_subscription(Clock, '/clock', lambda m: got.setdefault('clock', m),
                                 subscription_qos())
        executor = rclpy.executors.SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        deadline = time.monotonic() + 30
        while len(got) < 2 and time.monotonic() < deadline and proc.poll() is None:
            executor.spin_once(timeout_sec=0.1)
        assert len(got) == 2, ('no answer; plant output: '
                               f'{proc.stdout.read() if proc.poll() is not None else ""}')
        odom = got['odom']
        assert odom.header.frame_id == 'world' and odom.child_frame_id == 'base_link'
        assert (odom.pose.pose.position.x, odom.pose.pose.position.z) == (0.5, 0.5)
        assert got['clock'].clock.sec == 0 and got['clock'].clock.nanosec == 0
        # the process is the installed copy, not the editable source tree
        assert str(install) in ' '.join(map(str, site))
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
        proc.send_signal(2)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
    assert proc.returncode == 0
