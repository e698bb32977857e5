"""The package layers: imports point down only, a package's tests import only it and what is
below it, every import is declared in package.xml, no package holds more than a third of the
package code, and the node table agrees with setup.py's entry points.

Imports are read with ``ast`` (module level and inside functions), so a lazy import counts too.
"""
from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

from quad_common import graph

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'src'

#: Layer of each package: a package may import its own layer's package (itself) and lower
#: layers only; packages on one layer do not import each other.
LAYERS = {
    'quad_common': 0,
    'quad_ros': 1,
    'quad_sim': 2, 'quad_wind': 2, 'quad_control': 2, 'quad_kernels': 2,
    'quad_recording': 3, 'quad_viz': 3, 'quad_batch': 3,
    'quad_analysis': 4,
    'quad_bringup': 5,
}

#: What a Python top-level module is declared as in package.xml: its rosdep key (checked in
#: ros/rosdistro's rosdep/python.yaml) or ROS package.  lz4 and zstd come with the rosbags
#: wheel (its own dependencies), so python3-rosbags-pip declares them.
DECLARED_AS = {
    'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
    'matplotlib': 'python3-matplotlib', 'pandas': 'python3-pandas', 'PIL': 'python3-pil',
    'mcap': 'mcap-ros2-support', 'rosbags': 'python3-rosbags-pip',
    'lz4': 'python3-rosbags-pip', 'backports': 'python3-rosbags-pip',
    'compression': 'python3-rosbags-pip',
    'rclpy': 'rclpy', 'rcl_interfaces': 'rcl_interfaces',
    'builtin_interfaces': 'builtin_interfaces',
    'nav_msgs': 'nav_msgs', 'geometry_msgs': 'geometry_msgs', 'std_msgs': 'std_msgs',
    'rosgraph_msgs': 'rosgraph_msgs', 'visualization_msgs': 'visualization_msgs',
    'ament_index_python': 'ament_index_python', 'tf2_msgs': 'tf2_msgs',
}
#: Modules with no rosdep key: installed with pip (requirements.txt, the Dockerfile's venv);
#: the package's setup.py must name them (install_requires or extras_require).
PIP_ONLY = {'osqp': 'osqp', 'dask': 'dask', 'pyarrow': 'pyarrow', 'numba': 'numba'}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), str(path))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name.split('.')[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split('.')[0])
    return out


def _files(package: str, tests: bool) -> list[Path]:
    base = SRC / package / ('test' if tests else package)
    return sorted(base.rglob('*.py')) if base.exists() else []


@pytest.mark.parametrize('package', list(LAYERS))
@pytest.mark.parametrize('tests', [False, True], ids=['code', 'tests'])
def test_imports_point_down_only(package, tests):
    bad = []
    for path in _files(package, tests):
        for mod in _imports(path):
            if mod in LAYERS and mod != package and LAYERS[mod] >= LAYERS[package]:
                bad.append(f'{path.relative_to(ROOT)} imports {mod}')
    assert not bad, '\n'.join(bad)


def _declared(package: str) -> set[str]:
    text = (SRC / package / 'package.xml').read_text()
    return set(re.findall(r'<(?:exec_|build_|test_)?depend>([^<]+)</', text))


@pytest.mark.parametrize('package', list(LAYERS))
def test_every_import_is_declared_in_package_xml(package):
    declared = _declared(package)
    stdlib = set(sys.stdlib_module_names)
    missing = []
    for path in _files(package, False):
        for mod in _imports(path):
            if mod == package or mod in stdlib or mod == '__future__':
                continue
            if mod in PIP_ONLY:
                if PIP_ONLY[mod] not in (SRC / package / 'setup.py').read_text():
                    missing.append(f'{path.relative_to(ROOT)} imports {mod} (pip only): '
                                   f'name it in setup.py')
                continue
            key = mod if mod in LAYERS else DECLARED_AS.get(mod)
            if key is None:
                missing.append(f'{path.relative_to(ROOT)}: {mod} has no known package key')
            elif key not in declared:
                missing.append(f'{path.relative_to(ROOT)} imports {mod}: declare {key}')
    assert not missing, '\n'.join(missing)


def test_no_package_holds_more_than_a_third_of_the_code():
    lines = {p: sum(len(f.read_text().splitlines()) for f in _files(p, False)) for p in LAYERS}
    total = sum(lines.values())
    big = {p: n for p, n in lines.items() if n > total / 3}
    assert not big, f'{big} of {total} lines'


def test_setup_entry_points_match_the_node_table():
    for spec in graph.NODES:
        setup = (SRC / spec.package / 'setup.py').read_text()
        module = spec.module
        assert f"'{spec.executable} = {module}:main'" in setup, (spec.name, spec.package)
        assert (SRC / spec.package / Path(*module.split('.'))).with_suffix('.py').exists()


def test_step_order_is_derived_and_ends_with_the_plant():
    names = [n.name for n in graph.STEP_ORDER]
    assert names[-1] == 'plant' and set(names) == set(graph.GRAPH_NODES)
    produced = {t for n in graph.LOCKSTEP_NODES for t in n.lead_outputs}
    for spec in graph.STEP_ORDER:
        assert set(spec.inputs) <= produced, spec.name
        produced.update(spec.outputs)


def test_no_package_holds_more_than_18_percent_of_the_package_code():
    """Packages stay small and of one job: none holds more than 18 % of the lines of the
    packages' modules (their tests and setup.py not counted)."""
    lines = {}
    for pkg in sorted(p.name for p in (ROOT / 'src').iterdir() if (p / 'package.xml').exists()):
        lines[pkg] = sum(len(f.read_text().splitlines())
                         for f in (ROOT / 'src' / pkg / pkg).rglob('*.py'))
    total = sum(lines.values())
    biggest = max(lines, key=lines.get)
    assert lines[biggest] <= 0.18 * total, (biggest, lines[biggest], total)
