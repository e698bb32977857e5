"""``quad-analyze``: figures and metrics of recorded runs.

    quad-analyze BAG [BAG ...] --out DIR [--svg] [--animate] [--names a,b] [--recover] [--force]

For each bag: read it (``bag.read_bag``), take the run's parameters from the bag (custom data
``quad_eso_mpc.parameters``; missing ones fall back to the defaults of
``quad_common.parameters``, with a warning), write ``metrics.json``, ``metrics.md`` and the
figures.  Every chunk CRC of an MCAP bag is checked; a corrupt bag is refused unless
``--recover``, which keeps the sound chunks (naming the dropped ones), refuses a recovered
bag that holds no run parameters (the defaults would be silently wrong) and writes a
repaired copy of the bag, ``repaired_bag/`` beside the metrics.  One bag: everything in
DIR.  Several bags: one sub-folder per bag (named after the run), plus ``comparison.md`` /
``comparison.json`` and overlay figures in DIR.
An optional topic the bag has no message of (the observers' estimates, when a replacement
node publishes none) is named on one line; metrics.json lists it in ``absent_topics`` and
the metrics that need it are null.

An earlier analysis in DIR (or in a run's sub-folder) is never overwritten: its files are
named and nothing is written, unless ``--force``, which removes them once the bags are read.

Exit status: 0 on success, 1 for a bag that does not hold one complete run (unless
``--allow-partial``), 2 for an unreadable bag, bad arguments or an earlier analysis in DIR
(one line on stderr, ``quad-analyze: error: ...``, no traceback).
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import sys
from pathlib import Path
from typing import Any, Sequence

from quad_common import exit_codes, graph
from quad_recording.bag_reader import BagError, IncompleteRun, check_complete, read_bag
from quad_recording.bag_repair import repair_bag

from .metrics import compute_metrics, null_for_absent, write_comparison, write_metrics

PROG = 'quad-analyze'
#: What an analysis writes into a folder besides its figures (``fig*.png`` / ``fig*.svg``).
RESULT_FILES = ('metrics.json', 'metrics.md', 'comparison.json', 'comparison.md',
                'animation.gif')


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=PROG, description='Figures (paper figs 5-8, observers, errors, rotors) and metrics '
        '(SPEC section 9) of recorded runs; a comparison table when several bags are given.')
    p.add_argument('bags', nargs='+', metavar='BAG',
                   help='rosbag2 folder (or .mcap file) written by the recorder')
    p.add_argument('--out', '-o', required=True, metavar='DIR', help='output folder')
    p.add_argument('--svg', action='store_true', help='write SVG figures instead of PNG')
    p.add_argument('--animate', action='store_true',
                   help='also write a 3-D GIF of each flight (animation.gif)')
    p.add_argument('--names', metavar='A,B', help='comma-separated run names, one per bag '
                   '(default: the bag folder names)')
    p.add_argument('--namespace', metavar='NS',
                   help="vehicle namespace in the bag (default: detected, e.g. 'quad')")
    p.add_argument('--recover', action='store_true',
                   help='analyse the complete messages of a truncated bag (writer killed) '
                   'or the sound chunks of a corrupt one (a chunk CRC fails) instead of '
                   'refusing it, and write a repaired copy of the bag (DIR/repaired_bag)')
    p.add_argument('--allow-partial', action='store_true',
                   help='analyse a bag whose step topics do not hold exactly steps 0..N once '
                   '(metrics.json then says "partial": true and lists the missing steps) '
                   'instead of refusing it')
    p.add_argument('--no-figures', action='store_true', help='metrics only')
    p.add_argument('--force', action='store_true',
                   help='replace an earlier analysis in --out (its metrics, comparison, '
                   'figures and animation are removed) instead of refusing')
    return p


def _safe(name: str) -> str:
    return re.sub(r'[^A-Za-z0-9._-]+', '_', name).strip('._') or 'run'


def run_names(bags: Sequence[str], names: str | None,
              parser: argparse.ArgumentParser) -> list[str]:
    if names:
        out = [n.strip() for n in names.split(',')]
        if len(out) != len(bags) or not all(out):
            parser.error(f'--names gives {len(out)} names for {len(bags)} bags')
    else:
        out = [_default_name(Path(b)) for b in bags]
    seen: dict[str, int] = {}
    unique = []
    for n in out:
        k = seen.get(n, 0)
        seen[n] = k + 1
        unique.append(n if k == 0 else f'{n}_{k + 1}')
    return unique


def _default_name(path: Path) -> str:
    """The bag folder's name, or its parent's for the launcher's ``<run>/bag`` layout."""
    path = path.resolve() if path.exists() else path
    name = path.stem if path.suffix in ('.mcap', '.db3') else path.name
    if name == 'bag' and path.parent.name:
        return path.parent.name
    return name or 'run'


def earlier_analysis(out: Path, names: Sequence[str]) -> list[Path]:
    """Files of an earlier analysis that this one would overwrite or leave mixed with its
    own: ``RESULT_FILES`` and figures in ``out`` and, for several runs, in their sub-folders."""
    folders = [out] + ([out / _safe(n) for n in names] if len(names) > 1 else [])
    found: list[Path] = []
    for folder in folders:
        if not folder.is_dir():
            continue
        found += [folder / n for n in RESULT_FILES if os.path.lexists(folder / n)]
        found += sorted(f for f in folder.iterdir()
                        if f.name.startswith('fig') and f.suffix in ('.png', '.svg'))
    return found


def absent_line(name: str, record: Any) -> str | None:
    """One line naming the run's absent topics and the metrics that are null for them."""
    absent = record.meta.get('absent_topics') or []
    if not absent:
        return None
    null = null_for_absent(record)
    return (f'{name}: absent topics (no message in the bag; optional, only sinks read them): '
            f'{", ".join(absent)}; null for that: {", ".join(null) or "no metric"}')


def run_parameters(record: Any, label: str) -> dict[str, Any]:
    """The bag's parameters over the defaults of every node; warns about the fallback."""
    specs = graph.all_parameter_specs(graph.GRAPH_NODES)
    params = {name: spec.default for name, spec in specs.items()}
    stored = record.meta.get('parameters')
    if stored is None:
        _warn(f'{label}: no parameters in the bag (custom data quad_eso_mpc.parameters); '
              'using the declared defaults')
    else:
        params.update(stored)
    return params


def partial_fields(record: Any) -> dict[str, Any]:
    """What metrics.json adds for a run that is not exactly steps 0..N once on every step
    topic (``record.meta['completeness']``): ``partial`` and the missing or repeated step
    ranges per topic; {} for a complete run.  Shared by quad-analyze and the launcher."""
    report = record.meta.get('completeness') or {}
    if report.get('complete', True):
        return {}
    return {'partial': True, 'incomplete': {'missing': report['missing'],
                                            'conflicts': report['conflicts']}}


def _warn(message: str) -> None:
    print(f'{PROG}: warning: {message}', file=sys.stderr)


def _summary(name: str, m: dict[str, Any]) -> str:
    def f(v: Any) -> str:
        return '-' if v is None else f'{v:.4g}'
    return (f'{name}: rmse_3d_after_5s={f(m["rmse_3d_after_5s"])} m, '
            f'rmse_3d_wind={f(m["rmse_3d_wind"])} m, max_error_wind={f(m["max_error_wind"])} m, '
            f'saturation_steps={m["saturation_steps"]}, steps={m["steps"]}')


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        names = run_names(args.bags, args.names, parser)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2, message printed)
        return exc.code if isinstance(exc.code, int) else 2
    out = Path(args.out)
    fmt = 'svg' if args.svg else 'png'
    earlier = earlier_analysis(out, names)
    if earlier and not args.force:
        shown = ', '.join(str(f.relative_to(out)) for f in earlier)
        print(f'{PROG}: error: {out} holds an earlier analysis ({shown}); choose another '
              '--out or give --force', file=sys.stderr)
        return exit_codes.BAD_INPUT

    try:
        loaded = []
        for bag, name in zip(args.bags, names):
            record = read_bag(bag, namespace=args.namespace, recover=args.recover)
            for w in record.meta.get('warnings', []):
                _warn(f'{bag}: {w}')
            recovered = record.meta.get('truncated') or record.meta.get('bad_chunks')
            if recovered and 'parameters' not in record.meta:
                raise BagError(f'{bag}: recovered, but the bag holds no run parameters (custom '
                               'data quad_eso_mpc.parameters): refusing to analyse it with '
                               'default parameters')
            try:
                check_complete(record)
            except IncompleteRun as err:
                if not args.allow_partial:
                    print(f'{PROG}: error: {bag}: {err} (analyse it anyway with '
                          '--allow-partial)', file=sys.stderr)
                    return exit_codes.FAILED
                _warn(f'{bag}: {err}; analysing the partial run (--allow-partial)')
            loaded.append((name, bag, record))
        for name, bag, record in loaded:
            if record.meta.get('truncated') or record.meta.get('bad_chunks'):
                dest = (out / _safe(name) if len(loaded) > 1 else out) / 'repaired_bag'
                if dest.is_dir() and not dest.is_symlink() and {
                        f.name for f in dest.iterdir()} <= {'metadata.yaml', 'repaired_bag.mcap'}:
                    shutil.rmtree(dest)    # the copy an earlier --recover wrote here
                if dest.exists() or dest.is_symlink():
                    raise BagError(f'{bag}: {dest} exists and is not a repaired bag: not '
                                   'overwriting it')
                fixed = repair_bag(bag, dest)
                print(f'{name}: wrote repaired bag {fixed.path} ({fixed.messages} messages; '
                      f'{len(fixed.dropped)} corrupt chunk(s) dropped)')
    except BagError as err:
        print(f'{PROG}: error: {err}', file=sys.stderr)
        return exit_codes.BAD_INPUT

    try:
        for f in earlier:            # --force: the bags are read, the earlier analysis goes
            f.unlink()
        from . import figures  # matplotlib only when needed
        several = len(loaded) > 1
        results = []
        runs = []
        for name, bag, record in loaded:
            params = run_parameters(record, bag)
            metrics = compute_metrics(record, params)
            metrics['run_name'] = name
            metrics['bag'] = str(bag)
            if record.meta.get('truncated'):
                metrics['truncated'] = True
            metrics.update(partial_fields(record))
            folder = out / _safe(name) if several else out
            write_metrics(metrics, folder, title=name)
            if not args.no_figures:
                figures.save_figures([figures.Run(name, record, params)], folder, fmt=fmt)
                if args.animate:
                    figures.animate(record, folder / 'animation.gif', params=params)
            results.append((name, metrics))
            runs.append(figures.Run(name, record, params))
            line = absent_line(name, record)
            if line is not None:
                print(line)
            print(_summary(name, metrics))
        if several:
            write_comparison(results, out)
            if not args.no_figures:
                figures.save_figures(runs, out, fmt=fmt)
    except OSError as err:
        print(f'{PROG}: error: cannot write to {out}: {err.strerror or err}', file=sys.stderr)
        return exit_codes.BAD_INPUT
    print(f'wrote {out}')
    return exit_codes.OK


if __name__ == '__main__':
    sys.exit(main())
