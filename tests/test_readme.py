"""The README and docs/: generated tables current, lists true to the code, short, no dead links.

The node, scenario and console-script lists are checked against the code independently of
the generator that writes them (``scripts/gen_readme_tables.py``): the node table
(``quad_common.graph``), the scenario folder, and the ``console_scripts`` of every package's
setup.py read as text.
"""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / 'README.md'
DOCS = sorted((ROOT / 'docs').glob('*.md'))

#: The README is the entry point; everything else lives in docs/ (about 12 KB, as agreed
#: when it was cut down from 95 KB).
README_MAX_BYTES = 12 * 1024


def _block(text: str, name: str) -> str:
    m = re.search(rf'<!-- BEGIN {name} -->\n(.*?)<!-- END {name} -->', text, re.S)
    assert m, f'README has no {name} block'
    return m.group(1)


def test_readme_tables_are_current():
    res = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'gen_readme_tables.py'),
                          '--check'])
    assert res.returncode == 0, 'README tables are stale: run scripts/gen_readme_tables.py'


def test_the_readme_is_short():
    size = len(README.read_bytes())
    assert size <= README_MAX_BYTES, f'README is {size} bytes; move detail to docs/'


def test_the_readme_lists_every_node_with_its_package_and_executable():
    from quad_common import graph
    rows = re.findall(r'^\| (\w+) \| `(\w+) (\w+)` \|', _block(README.read_text(),
                                                               'readme-nodes'), re.M)
    assert rows[1:] == [(n.name, n.package, n.executable) for n in graph.NODES]   # [0]: head
    lockstep = len(graph.LOCKSTEP_NODES)
    words = {5: 'Five', 6: 'Six', 7: 'Seven', 4: 'Four'}
    assert f'{words[lockstep]} lockstep nodes close the loop' in README.read_text()
    sinks = [n.name for n in graph.NODES if not n.lockstep]
    assert sinks == ['recorder', 'visualizer'], 'the intro names a recorder and a visualizer'


def test_the_readme_lists_every_scenario():
    names = re.findall(r'`(\w+)`', _block(README.read_text(), 'readme-scenarios'))
    on_disk = sorted(p.stem for p in (ROOT / 'src' / 'quad_bringup' / 'config').glob('*.yaml'))
    assert names == on_disk


def test_the_readme_lists_every_console_script():
    listed = re.findall(r'`([\w-]+)`', _block(README.read_text(), 'readme-scripts'))
    from quad_common import graph
    nodes = {n.executable for n in graph.NODES}
    declared = set()
    for setup in (ROOT / 'src').glob('*/setup.py'):
        declared |= set(re.findall(r"'([\w-]+) = [\w.]+:\w+'", setup.read_text()))
    assert listed == sorted(declared - nodes)
    assert declared >= nodes, 'every node executable is a console script'


def test_no_issue_numbers_in_the_readme_or_docs():
    for path in (README, *DOCS):
        for n, line in enumerate(path.read_text().splitlines(), 1):
            assert not re.search(r'\bissues? #?\d+|\bissue-\d+|#\d{1,3}\b(?![\w-])', line, re.I), \
                f'{path.relative_to(ROOT)}:{n} cites an issue number: {line.strip()}'


def test_every_relative_link_resolves():
    for path in (README, *DOCS):
        for target in re.findall(r'\]\(([^)#\s]+)(?:#[^)]*)?\)', path.read_text()):
            if '://' in target:
                continue
            assert (path.parent / target).exists(), \
                f'{path.relative_to(ROOT)} links to a missing {target}'
