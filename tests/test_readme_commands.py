"""The commands of the README and of the docs it sends a newcomer to work as written (after
``make setup``).

Every command line of their shell code blocks (``DOCUMENTED``) is classified: the quick ones (every
``--help``, every ``--no-ros`` run, ``quad-analyze`` on bags the test makes first) are run
as written with ``bash -c`` from the repository root, and must exit 0; the others (make
targets, graph runs of the full scenario) are named with the test that covers them instead.
A command that fits no class fails the test, so a new documented command cannot slip by.

"From the repository root" is a mirror of it in a temporary folder: a symlink to each
top-level entry (``.venv`` to the venv these tests run in, as ``make setup`` makes it), so
that the commands' relative ``out/...`` folders land in the temporary folder, not in the
checkout.
"""
from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from launching import ROOT, env

README = ROOT / 'README.md'
#: The README and the docs that took over its run instructions (the three modes, your own
#: node, ros2 run and Docker).
DOCUMENTED = (README, ROOT / 'docs' / 'running.md', ROOT / 'docs' / 'own_node.md',
              ROOT / 'docs' / 'ros.md')
VENV = Path(sys.executable).parent.parent

#: Commands not run here, and why (the test that covers them).
NOT_QUICK = [
    (re.compile(r'^make (demo|test)\b'), 'make targets: `make test` is this suite; `make '
     'demo` is the multi-process paper run of tests/test_graph.py'),
    (re.compile(r'^docker '), 'no Docker engine on these machines: tests/test_docker.py '
     'checks every path and command of docker/, hadolint lints the Dockerfile'),
    (re.compile(r'ros2_ws/launch\.py(?!.*--no-ros)(?!.*--help)'), 'a graph run of the full '
     'scenario: tests/test_graph.py and tests/test_installed.py run the graph modes'),
    (re.compile(r"^'?ROS_DOMAIN_ID=<printed>'? .*examples/"), 'your own node beside a launch: '
     'tests/test_own_node.py runs it as written with the printed domain'),
]


def documented_commands() -> list[str]:
    """The command lines of every file of ``DOCUMENTED``, in order."""
    return [cmd for path in DOCUMENTED for cmd in readme_commands(path.read_text())]


def readme_commands(text: str) -> list[str]:
    """Command lines of the ```sh / ```bash / ``` blocks: comments dropped, continuations
    joined."""
    out: list[str] = []
    for block in re.findall(r'^```(?:sh|bash|shell)?\n(.*?)^```', text, re.M | re.S):
        pending = ''
        for line in block.splitlines():
            line = pending + line
            pending = ''
            if line.rstrip().endswith('\\'):
                pending = line.rstrip()[:-1] + ' '
                continue
            words = shlex.split(line, comments=True)
            if words:
                out.append(shlex.join(words))
    return out


def classify(cmd: str) -> str:
    """'run', or the reason it is not run here."""
    if '--help' in cmd or '--no-ros' in cmd or cmd.startswith('.venv/bin/quad-analyze '):
        return 'run'
    for pattern, why in NOT_QUICK:
        if pattern.search(cmd):
            return why
    raise AssertionError(f'documented command fits no class (run it or say why not): {cmd}')


@pytest.fixture
def repo_root(tmp_path) -> Path:
    root = tmp_path / 'repo'
    root.mkdir()
    for entry in ROOT.iterdir():
        if entry.name not in ('.venv', 'out', '.git'):
            (root / entry.name).symlink_to(entry)
    (root / '.venv').symlink_to(VENV)
    return root


def test_the_readme_has_commands_and_each_is_classified():
    cmds = documented_commands()
    runs = [c for c in cmds if classify(c) == 'run']
    assert len(cmds) >= 8 and len(runs) >= 4, cmds
    for cmd in cmds:
        first = shlex.split(cmd)[0]
        if first.startswith('ROS_DOMAIN_ID='):
            first = shlex.split(cmd)[1]
        assert first.startswith(('.venv/bin/', 'make', 'docker')), \
            f'not runnable as written after make setup (use .venv/bin/...): {cmd}'


@pytest.mark.ros
def test_the_quick_readme_commands_work_as_written(repo_root, domain_id):
    e = env(domain_id)
    ran = []
    for cmd in documented_commands():
        if classify(cmd) != 'run':
            continue
        for bag in [w for w in shlex.split(cmd) if w.endswith('/bag')]:
            if not (repo_root / bag).exists():   # make the bag it analyses: a short run
                made = subprocess.run(
                    [sys.executable, 'ros2_ws/launch.py', '--in-process', '--quiet',
                     '--duration', '1', '--domain-id', str(domain_id), '--out',
                     str(Path(bag).parent)], cwd=repo_root, env=e, capture_output=True,
                    text=True, timeout=120)
                assert made.returncode == 0, made.stderr
        res = subprocess.run(['bash', '-c', cmd], cwd=repo_root, env=e, capture_output=True,
                             text=True, timeout=180)
        assert res.returncode == 0, f'{cmd}\n{res.stdout[-2000:]}\n{res.stderr[-2000:]}'
        assert 'Traceback' not in res.stderr, cmd
        ran.append(cmd)
    assert any('--no-ros' in c for c in ran) and any('quad-analyze' in c for c in ran), ran
    assert (repo_root / 'out' / 'compare' / 'comparison.md').exists()
    assert not (repo_root / 'out').is_symlink()   # the outputs stayed out of the checkout
