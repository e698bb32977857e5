"""Every kernel module compiles without fastmath or parallel (bit-for-bit equality with the
numpy paths needs IEEE order: no FMA contraction, no re-association, no parallel reduction),
and with numpy's error model (a division by zero gives inf / NaN, as numpy does)."""
import importlib
import pathlib

import numba
import pytest

#: every module of the package but the decorator's, the layout rule's and the package's own
MODULES = sorted(p.stem for p in (pathlib.Path(__file__).parents[1] / 'quad_kernels').glob('*.py')
                 if p.stem not in ('__init__', 'jit', 'layout'))


def test_the_package_has_its_six_kernel_modules():
    assert MODULES == ['check', 'control', 'lead', 'metrics', 'plant', 'wind']


@pytest.mark.parametrize('name', MODULES)
def test_kernels_compile_without_fastmath_or_parallel(name):
    module = importlib.import_module(f'quad_kernels.{name}')
    jitted = [v for v in vars(module).values()
              if isinstance(v, numba.core.registry.CPUDispatcher)]
    assert jitted, name
    for f in jitted:
        opts = f.targetoptions
        assert not opts.get('fastmath'), f
        assert not opts.get('parallel'), f
        assert opts.get('error_model') == 'numpy', f


def test_layout_rows_are_padded_contiguous_views():
    """``layout.rows``: the requested shape, each row contiguous, rows ``PAD`` doubles
    further apart than the view is wide (not one L1 set at B = 1024), zeros on request."""
    from quad_kernels import layout
    a = layout.rows(3, 5, 1024, zeros=True)
    assert a.shape == (3, 5, 1024) and a.dtype.kind == 'f' and not a.any()
    assert a.strides == (8 * 5 * (1024 + layout.PAD), 8 * (1024 + layout.PAD), 8)
    assert all(r.flags.c_contiguous for r in a[1])
