#!/usr/bin/env python3
"""Regenerate the README's topic and parameter tables from the code that defines them.

The tables sit between ``<!-- BEGIN name -->`` and ``<!-- END name -->`` markers; this script
rewrites them from ``quad_common.topics`` and ``quad_common.parameters``.  A test checks that
the README is up to date (``--check``).
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from quad_common import parameters, topics

README = Path(__file__).resolve().parents[1] / 'README.md'


def topic_table() -> str:
    rows = ['| topic | type | publisher | subscribers | Float64MultiArray layout |',
            '|---|---|---|---|---|']
    for t in (*topics.ALL, topics.RECORDER_READY):
        layout = ', '.join(t.layout.fields) if t.layout else ''
        subs = ', '.join(t.subscribers) or 'recorder'
        rows.append(f'| `{topics.resolved(t)}` | `{t.type}` | {t.publisher} | {subs} | '
                    f'{layout or t.description} |')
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
    users: dict[str, list[str]] = {}
    for node, specs in parameters.NODE_PARAMETERS.items():
        for s in specs:
            users.setdefault(s.name, []).append(node)
    rows = ['| parameter | nodes | default | allowed | unit | meaning |',
            '|---|---|---|---|---|---|']
    for name, spec in parameters.all_specs().items():
        rows.append(f'| `{name}` | {", ".join(users[name])} | `{_fmt(spec.default)}` | '
                    f'{spec.allowed()} | {spec.unit} | {spec.description} |')
    return '\n'.join(rows)


def render(text: str) -> str:
    for name, body in (('topics', topic_table()), ('parameters', parameter_table())):
        pattern = re.compile(rf'(<!-- BEGIN {name} -->\n).*?(<!-- END {name} -->)', re.S)
        text = pattern.sub(lambda m: m.group(1) + body + '\n' + m.group(2), text)
    return text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--check', action='store_true', help='exit 1 if the README is stale')
    args = ap.parse_args(argv)
    text = README.read_text()
    new = render(text)
    if args.check:
        return 0 if new == text else 1
    README.write_text(new)
    return 0


if __name__ == '__main__':
    sys.exit(main())
