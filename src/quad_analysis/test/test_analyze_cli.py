"""quad-analyze on bags that are bad or incomplete: one line on stderr and the exit code.

Bad bags (missing, empty, truncated, not a bag) exit 2; a bag that does not hold exactly one
complete run exits 1 naming the topics and missing steps, unless ``--allow-partial``, which
marks metrics.json ``partial`` with the ranges.  An optional topic without any message is
absent, not a gap (``absent_topics``).  An earlier analysis in --out is refused (exit 2)
unless ``--force``.  The last tests run the console script as a user types it.
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from quad_analysis import analyze
from quad_recording.bag_writer import BagWriter
from quad_recording.testing import STEPS, write_synthetic_bag


def _analyze(path: Path, tmp_path: Path, capsys, *extra: str) -> tuple[int, list[str]]:
    code = analyze.main([str(path), '--out', str(tmp_path / 'out'), '--no-figures', *extra])
    return code, capsys.readouterr().err.strip().splitlines()


def _one_error_line(err: list[str]) -> str:
    errors = [ln for ln in err if ': error: ' in ln]
    assert len(errors) == 1 and errors[0].startswith('quad-analyze: error: '), err
    assert not any('Traceback' in ln for ln in err)
    return errors[0]


@pytest.mark.parametrize('kind', ['missing', 'empty', 'truncated', 'text_file'])
def test_bad_bag_exits_2_with_one_line(tmp_path, capsys, kind):
    path = tmp_path / kind
    if kind == 'empty':
        BagWriter(path).close()
    elif kind == 'truncated':
        write_synthetic_bag(path)
        mcap = path / f'{kind}.mcap'
        mcap.write_bytes(mcap.read_bytes()[:mcap.stat().st_size // 2])
    elif kind == 'text_file':
        path = tmp_path / 'notes.txt'
        path.write_text('hello')
    code, err = _analyze(path, tmp_path, capsys)
    assert code == 2
    _one_error_line(err)


def test_truncated_bag_with_recover_is_a_partial_run(tmp_path, capsys):
    path = tmp_path / 'cut'
    write_synthetic_bag(path)
    mcap = path / 'cut.mcap'
    mcap.write_bytes(mcap.read_bytes()[:mcap.stat().st_size // 2])
    code, err = _analyze(path, tmp_path, capsys, '--recover')
    assert code == 1
    assert 'missing steps' in _one_error_line(err) and '--allow-partial' in err[-1]
    code, err = _analyze(path, tmp_path, capsys, '--recover', '--allow-partial')
    assert code == 0
    metrics = json.loads((tmp_path / 'out' / 'metrics.json').read_text())
    assert metrics['truncated'] is True and metrics['partial'] is True
    assert metrics['incomplete']['missing']['/quad/odometry'].endswith(f'-{STEPS - 1}')


def test_complete_bag_is_not_partial(synthetic_bag, tmp_path, capsys):
    code, err = _analyze(synthetic_bag, tmp_path, capsys)
    assert code == 0, err
    metrics = json.loads((tmp_path / 'out' / 'metrics.json').read_text())
    assert 'partial' not in metrics and metrics['steps'] == STEPS - 1


# ---- as a user runs it: the console script -----------------------------------------------------

QUAD_ANALYZE = Path(sys.executable).parent / 'quad-analyze'


def _run(*args: str | Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(QUAD_ANALYZE), *map(str, args)], capture_output=True, text=True,
                          timeout=180)


def _error_line(res: subprocess.CompletedProcess) -> str:
    assert 'Traceback' not in res.stderr, res.stderr
    return _one_error_line(res.stderr.strip().splitlines())


def test_optional_topics_without_messages_are_absent_and_listed(tmp_path):
    """The observers' estimates (only sinks read them) with no message at all, one without a
    channel and one with a silent channel: analysed, listed in one line and in metrics.json,
    their metrics null; the others computed."""
    bag = tmp_path / 'own'
    write_synthetic_bag(bag, skip=('position_observer',),
                        omit={'attitude_observer': range(STEPS)})
    res = _run(bag, '--out', tmp_path / 'out')
    assert res.returncode == 0, res.stderr
    absent = ['/quad/attitude_observer', '/quad/position_observer']
    lines = [ln for ln in res.stdout.splitlines() if 'absent topics' in ln]
    assert len(lines) == 1 and all(t in lines[0] for t in absent), res.stdout
    assert 'observer_rmse.phi' in lines[0] and 'observer_rmse_wind.z' in lines[0], lines[0]
    metrics = json.loads((tmp_path / 'out' / 'metrics.json').read_text())
    assert metrics['absent_topics'] == absent and 'partial' not in metrics
    assert all(v is None for v in metrics['observer_rmse'].values()), metrics['observer_rmse']
    assert metrics['rmse_3d'] is not None and metrics['steps'] == STEPS - 1
    assert (tmp_path / 'out' / 'fig9_observers.png').stat().st_size > 0
    # a complete bag lists none
    write_synthetic_bag(tmp_path / 'full')
    res = _run(tmp_path / 'full', '--out', tmp_path / 'full_out', '--no-figures')
    assert res.returncode == 0 and 'absent' not in res.stdout, res.stdout
    assert json.loads((tmp_path / 'full_out' / 'metrics.json').read_text())[
        'absent_topics'] == []


@pytest.mark.parametrize('omit, named', [
    ({'attitude_observer': range(10, 20)}, '/quad/attitude_observer: missing steps 10-19'),
    ({'control': range(STEPS)}, f'/quad/control: missing steps 0-{STEPS - 1}'),
], ids=['published optional topic with a gap', 'required topic without messages'])
def test_a_gap_or_a_silent_required_topic_is_still_an_error(tmp_path, omit, named):
    bag = tmp_path / 'bag'
    write_synthetic_bag(bag, omit=omit)
    res = _run(bag, '--out', tmp_path / 'out', '--no-figures')
    assert res.returncode == 1, res.stderr
    assert named in _error_line(res)
    assert not (tmp_path / 'out').exists()


def _files(folder: Path) -> dict[str, tuple[bytes, int]]:
    return {str(p.relative_to(folder)): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted(folder.rglob('*')) if p.is_file()}


def test_an_earlier_analysis_is_not_overwritten_without_force(synthetic_bag, tmp_path):
    out = tmp_path / 'out'
    assert _run(synthetic_bag, '--out', out, '--svg').returncode == 0
    before = _files(out)
    res = _run(synthetic_bag, '--out', out)
    assert res.returncode == 2
    line = _error_line(res)
    assert line.startswith(f'quad-analyze: error: {out} holds an earlier analysis (')
    assert 'metrics.json' in line and 'metrics.md' in line and 'fig5_wind.svg' in line, line
    assert '--force' in line and res.stdout == ''
    assert _files(out) == before, 'a refused analysis changed the folder'
    # --force: replaced, the earlier SVG figures removed (not left mixed with the new PNGs)
    res = _run(synthetic_bag, '--out', out, '--force')
    assert res.returncode == 0, res.stderr
    assert (out / 'fig5_wind.png').exists() and not list(out.glob('*.svg'))
    # an unreadable bag with --force leaves the earlier analysis alone
    res = _run(tmp_path / 'nope', '--out', out, '--force')
    assert res.returncode == 2 and (out / 'metrics.json').exists()


def test_an_earlier_analysis_in_a_runs_sub_folder_is_named(synthetic_bag, tmp_path):
    out = tmp_path / 'out'
    (out / 'b').mkdir(parents=True)
    (out / 'b' / 'metrics.json').write_text('{}\n')
    (out / 'notes.txt').write_text('mine\n')     # not an analysis file: no objection to it
    res = _run(synthetic_bag, synthetic_bag, '--names', 'a,b', '--out', out, '--no-figures')
    assert res.returncode == 2
    assert f'{out} holds an earlier analysis (b/metrics.json)' in _error_line(res)
    res = _run(synthetic_bag, synthetic_bag, '--names', 'a,b', '--out', out, '--no-figures',
               '--force')
    assert res.returncode == 0, res.stderr
    assert json.loads((out / 'b' / 'metrics.json').read_text())['run_name'] == 'b'
    assert (out / 'notes.txt').read_text() == 'mine\n' and (out / 'comparison.md').exists()
