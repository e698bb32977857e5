"""quad-analyze on synthetic bags: every figure is written and shows something."""
from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from quad_analysis import analyze, figures
from quad_recording.testing import SYNTH_PARAMS, expected_record, write_synthetic_bag

MIN_BYTES = 10_000


def _check_png(path) -> None:
    assert path.exists(), path
    assert path.stat().st_size > MIN_BYTES, (path, path.stat().st_size)
    with Image.open(path) as im:
        assert im.format == 'PNG' and im.width >= 400 and im.height >= 300
        px = np.asarray(im.convert('L'), dtype=float)
    # not a blank canvas: a good share of the pixels are drawn (axes, lines, text)
    assert (px < 250).mean() > 0.01, path
    assert px.std() > 5, path


def test_analyze_writes_every_png(synthetic_bag, tmp_path, capsys):
    out = tmp_path / 'out'
    assert analyze.main([str(synthetic_bag), '--out', str(out)]) == 0
    stdout = capsys.readouterr().out
    assert 'rmse_3d_after_5s' in stdout
    for stem in figures.FIGURES:
        _check_png(out / f'{stem}.png')
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['steps'] == 49 and metrics['scenario'] == 'synthetic'
    assert metrics['saturation_steps'] == 3  # k = 5, 22, 39
    assert metrics['defaulted_parameters'] == []
    assert '| rmse_3d |' in (out / 'metrics.md').read_text()


def test_svg_and_several_bags(tmp_path, capsys):
    a, b = tmp_path / 'a', tmp_path / 'b'
    write_synthetic_bag(a)
    write_synthetic_bag(b, params=None)  # falls back to defaults, with a warning
    out = tmp_path / 'out'
    assert analyze.main([str(a), str(b), '--out', str(out), '--svg',
                         '--names', 'eso on,eso off']) == 0
    err = capsys.readouterr().err
    assert 'warning' in err and 'no parameters in the bag' in err
    for run in ('eso_on', 'eso_off'):
        assert (out / run / 'metrics.json').exists()
        for stem in figures.FIGURES:
            svg = out / run / f'{stem}.svg'
            assert svg.stat().st_size > MIN_BYTES and svg.read_text().lstrip().startswith('<?xml')
    for stem in figures.FIGURES:
        assert (out / f'{stem}.svg').stat().st_size > MIN_BYTES  # overlays
    cmp = json.loads((out / 'comparison.json').read_text())
    assert set(cmp) == {'eso on', 'eso off'}
    assert '| quantity | eso on | eso off | unit |' in (out / 'comparison.md').read_text()


def test_names_must_match_bags(synthetic_bag, tmp_path, capsys):
    assert analyze.main([str(synthetic_bag), '--out', str(tmp_path), '--names', 'a,b']) == 2
    assert 'error' in capsys.readouterr().err


def test_help_exits_zero(capsys):
    assert analyze.main(['--help']) == 0
    assert '--animate' in capsys.readouterr().out


def test_overlay_png(tmp_path):
    rec = expected_record(50)
    paths = figures.save_figures([rec, rec], tmp_path, names=['one', 'two'],
                                 params=SYNTH_PARAMS)
    assert len(paths) == len(figures.FIGURES)
    for p in paths:
        _check_png(p)


@pytest.mark.slow
def test_animation_of_a_full_run_is_subsampled(tmp_path):
    """A 40 s run (4001 samples) gives a GIF of exactly ``max_frames`` frames at ``fps``: the
    frames are subsampled, not one per step (that bounds the work; no wall-clock limit is
    asserted, since a shared machine's load would decide it).  30 frames instead of the
    default 120 test the same subsampling at a quarter of the drawing time."""
    rec = expected_record(4001)  # 40 s at 100 Hz
    path = figures.animate(rec, tmp_path / 'flight.gif', params=SYNTH_PARAMS, max_frames=30,
                           fps=15)
    with Image.open(path) as im:
        assert im.format == 'GIF' and im.n_frames == 30, im.n_frames
        # GIF delays are whole centiseconds: 1000 / 15 ms is stored as 60 ms
        assert im.info.get('duration') == pytest.approx(1000 / 15, abs=10), im.info
    short = figures.animate(expected_record(12), tmp_path / 'short.gif', params=SYNTH_PARAMS,
                            max_frames=30)
    with Image.open(short) as im:
        assert im.n_frames == 12, im.n_frames   # fewer samples than max_frames: one each


@pytest.mark.slow
def test_analyze_animate_flag(synthetic_bag, tmp_path):
    out = tmp_path / 'anim'
    assert analyze.main([str(synthetic_bag), '--out', str(out), '--animate']) == 0
    assert (out / 'animation.gif').stat().st_size > MIN_BYTES
