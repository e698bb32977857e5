"""PEP 8 and type hints checked in CI: ``ruff check .`` (ruff.toml) and mypy (mypy.ini: the
pure cores, their nodes, quad_ros, quad_recording and quad_analysis) must report nothing.
Both tools come from the same environment as the Python running the tests (pinned in
requirements.txt)."""
from __future__ import annotations

import configparser
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
#: each tool takes a few seconds on the whole tree; the bound only stops a hung run
TIMEOUT = 120


def _run(args: list[str]) -> subprocess.CompletedProcess[str]:
    exe = BIN / args[0]
    assert exe.is_file(), f'{exe} not found: install requirements.txt (make setup)'
    return subprocess.run([str(exe), *args[1:]], cwd=ROOT, capture_output=True, text=True,
                          timeout=TIMEOUT)


def test_ruff_reports_nothing():
    proc = _run(['ruff', 'check', '--no-cache', '.'])
    assert proc.returncode == 0, f'ruff check . failed:\n{proc.stdout}{proc.stderr}'


#: The packages mypy checks (every package but the launcher and the visualizer).
CHECKED = ('quad_common', 'quad_ros', 'quad_sim', 'quad_wind', 'quad_control', 'quad_kernels',
           'quad_batch',
           'quad_recording', 'quad_analysis')


def test_mypy_checks_the_packages():
    config = configparser.ConfigParser()
    config.read(ROOT / 'mypy.ini')
    files = {f.strip() for f in config['mypy']['files'].split(',')}
    assert files == {f'src/{p}/{p}' for p in CHECKED}


def test_mypy_reports_nothing_on_the_checked_packages(tmp_path):
    proc = _run(['mypy', '--config-file', 'mypy.ini', '--cache-dir', str(tmp_path / 'cache')])
    assert proc.returncode == 0, f'mypy --config-file mypy.ini failed:\n{proc.stdout}{proc.stderr}'
