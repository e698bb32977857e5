#!/usr/bin/env python3
"""Regenerate the generated tables and lists of README.md and docs/ from the code.

They sit between ``<!-- BEGIN name -->`` and ``<!-- END name -->`` markers (README.md and any
docs/*.md); this script rewrites them from the node table (``quad_common.graph``), the topic
table (``quad_common.topics``), the parameter groups, the role registries, the scenario folder
and the packages' console scripts.  A test checks that the files are up to date (``--check``).
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from quad_common import graph, topics

ROOT = Path(__file__).resolve().parents[1]
FILES = (ROOT / 'README.md', *sorted((ROOT / 'docs').glob('*.md')))


def node_table() -> str:
    rows = ['| node | package | executable | subscribes | publishes |', '|---|---|---|---|---|']
    for n in graph.NODES:
        subs = ('every topic of the graph' if n.inputs == topics.ALL
                else ', '.join(f'`{topics.resolved(t)}`' for t in n.inputs))
        pubs = ', '.join(f'`{topics.resolved(t)}`' for t in n.all_outputs)
        rows.append(f'| {n.name} | {n.package} | `{n.executable}` | {subs} | {pubs} |')
    return '\n'.join(rows)


def topic_table() -> str:
    rows = ['| topic | type | publisher | subscribers | Float64MultiArray layout |',
            '|---|---|---|---|---|']
    for t in (*topics.RECORDED, topics.GRAPH_READY, topics.RECORD_PROGRESS, *topics.VIZ,
              topics.TF, *topics.MISSIONS):
        layout = ', '.join(t.layout.fields) if t.layout else ''
        pub = graph.publisher_of(t)
        subs = ', '.join(n.name for n in graph.subscribers_of(t, include_sinks=True))
        if t is topics.CLOCK:
            subs += ', every node (sim time)'
        if not subs and t in (*topics.VIZ, topics.TF):
            subs = 'RViz, Foxglove'
        if t is topics.PARAMETER_EVENTS:
            subs = 'recorder'
        publisher = pub.name if pub else ''
        if t in topics.MISSIONS:
            publisher = 'any node (docs/missions.md)'
        if t in (topics.GRAPH_READY, topics.PARAMETER_EVENTS):
            publisher = 'every node'      # each lockstep node announces; rclpy's events
        rows.append(f'| `{topics.resolved(t)}` | `{t.type}` | {publisher} | '
                    f'{subs} | {layout or t.description} |')
    return '\n'.join(rows)


def _fmt(v) -> str:
    if isinstance(v, tuple):
        return '[' + ', '.join(f'{x:g}' for x in v) + ']'
    if isinstance(v, float):
        return f'{v:g}'
    if isinstance(v, bool):
        return str(v).lower()
    return repr(v) if isinstance(v, str) else str(v)


def parameter_table() -> str:
    rows = ['| parameter | nodes | default | allowed | unit | meaning |',
            '|---|---|---|---|---|---|']
    for name, spec in graph.all_parameter_specs().items():
        rows.append(f'| `{name}` | {", ".join(graph.nodes_declaring(name))} | '
                    f'`{_fmt(spec.default)}` | {spec.allowed()} | {spec.unit} | '
                    f'{spec.description}{" (**settable at run time**)" if spec.mutable else ""} |')
    return '\n'.join(rows)


def registry_table() -> str:
    from quad_analysis.metrics import METRICS
    from quad_control.laws import ATTITUDE_LAWS, POSITION_LAWS
    from quad_control.references import REFERENCES
    from quad_sim.sensors import SENSORS
    from quad_wind.models import WIND_MODELS
    rows = ['| role | selected by | registered implementations |', '|---|---|---|']
    for reg, selector in ((WIND_MODELS, 'wind_model'), (REFERENCES, 'trajectory'),
                          (POSITION_LAWS, 'position_controller'),
                          (ATTITUDE_LAWS, 'attitude_controller'), (SENSORS, 'sensor_model')):
        impl = '; '.join(f'`{e.name}`: {e.description}' for e in reg)
        rows.append(f'| {reg.role} | `{selector}` | {impl} |')
    rows.append(f'| metric | (all computed) | {", ".join(f"`{m.name}`" for m in METRICS)} |')
    return '\n'.join(rows)


def readme_nodes() -> str:
    """The README's short node table: name, how ``ros2 run`` starts it, what it does."""
    rows = ['| node | `ros2 run` | role |', '|---|---|---|']
    for n in graph.NODES:
        rows.append(f'| {n.name} | `{n.package} {n.executable}` | {n.description} |')
    return '\n'.join(rows)


def readme_scenarios() -> str:
    from quad_bringup.scenario import scenario_names
    names = ', '.join(f'`{n}`' for n in scenario_names())
    return (f'Scenarios (`--scenario`; ROS 2 params files in `src/quad_bringup/config/`): '
            f'{names}.')


def console_scripts() -> list[str]:
    """Console scripts of the project's packages that are not node executables."""
    from importlib.metadata import distributions
    nodes = {n.executable for n in graph.NODES}
    return sorted({ep.name for d in distributions()
                   if (d.metadata['Name'] or '').replace('-', '_').startswith('quad_')
                   for ep in d.entry_points if ep.group == 'console_scripts'} - nodes)


def readme_scripts() -> str:
    return 'Console scripts: ' + ', '.join(f'`{s}`' for s in console_scripts()) + '.'


TABLES = {'readme-nodes': readme_nodes, 'readme-scenarios': readme_scenarios,
          'readme-scripts': readme_scripts, 'nodes': node_table, 'topics': topic_table,
          'parameters': parameter_table, 'registries': registry_table}


def render(text: str) -> str:
    for name, make in TABLES.items():
        pattern = re.compile(rf'(<!-- BEGIN {name} -->\n).*?(<!-- END {name} -->)', re.S)
        if pattern.search(text):
            body = make()
            text = pattern.sub(lambda m: m.group(1) + body + '\n' + m.group(2), text)
    return text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--check', action='store_true', help='exit 1 if a file is stale')
    args = ap.parse_args(argv)
    stale = []
    for path in FILES:
        if not path.exists():
            continue
        text = path.read_text()
        new = render(text)
        if new != text:
            stale.append(str(path.relative_to(ROOT)))
            if not args.check:
                path.write_text(new)
    if args.check and stale:
        print(f'stale generated tables in {", ".join(stale)}: run scripts/gen_readme_tables.py',
              file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
