"""The wind models (registry ``WIND_MODELS``) and the wind node's parameters.

A wind model implements ``quad_common.interfaces.WindModel``; to add one, write its module
(a class built from the wind node's parameters, and its parameter specs) and register it below
with one line.  ``wind_model`` selects it.
"""
from __future__ import annotations

from typing import Any, Mapping

from quad_common.interfaces import WindModel
from quad_common.parameters import SEED, check_ordered, float_spec, list_spec, register_group
from quad_common.registry import Registry
from quad_common.samples import Vec3, WindSample

from . import gust
from .dryden import DrydenConfig, DrydenWind

WIND_MODELS: Registry[WindModel] = Registry('wind model', WindModel)

DRYDEN_PARAMETERS = (
    float_spec('w20', 10.0, 'wind speed at 20 ft that sets the Dryden turbulence intensities '
               '(paper: 10)', 'm/s', 0.0, 100.0),
    float_spec('min_airspeed', 2.0, 'airspeed floor V_min of the Dryden filters (SPEC section 4)',
               'm/s', 0.01, 100.0),
)


class Dryden:
    """Dryden turbulence (``quad_wind.dryden``) of one form, as a ``WindModel``."""

    def __init__(self, params: Mapping[str, Any], form: str) -> None:
        self.generator = DrydenWind(DrydenConfig.from_params(params, form))

    def step(self, t: float, position: Vec3, velocity: Vec3) -> WindSample:
        world, uvw = self.generator.step(t, position, velocity)
        return WindSample(*world, *uvw)


def dryden_paper(params: Mapping[str, Any]) -> Dryden:
    """The paper's Dryden form (a named factory: the batched engine checks which is
    registered)."""
    return Dryden(params, 'paper')


def dryden_mil(params: Mapping[str, Any]) -> Dryden:
    """The MIL-HDBK-1797 Dryden form."""
    return Dryden(params, 'mil')


WIND_MODELS.register('dryden_paper', dryden_paper, DRYDEN_PARAMETERS,
                     'Dryden turbulence, first-order filters of the paper (eq 11-12)')
WIND_MODELS.register('dryden_mil', dryden_mil, DRYDEN_PARAMETERS,
                     'Dryden turbulence, MIL-HDBK-1797 spectra (second-order v, w)')
WIND_MODELS.register('gust', gust.GustWind, gust.PARAMETERS,
                     "mean wind plus a deterministic 1-cosine gust (MIL-F-8785C shape)")

WIND = (
    float_spec('wind_start', 10.0, 'start of the wind window (paper: 10 s)', 's', 0.0, 1e6),
    float_spec('wind_end', 25.0, 'end of the wind window (paper: 25 s)', 's', 0.0, 1e6),
    list_spec('mean_wind', (0.0, 0.0, 0.0), 'mean wind in world (paper: zero)', 'm/s', -100.0,
              100.0, 3),
    SEED,
)

WIND_MODEL_SELECTOR = WIND_MODELS.selector(
    'wind_model', 'dryden_paper', "wind model ('dryden_paper': the paper's Dryden turbulence)")


def _check_window(values: Mapping[str, Any]) -> None:
    check_ordered(values, 'wind_start', 'wind_end', 's', strict=False)


register_group('wind', lambda: (WIND_MODEL_SELECTOR, *WIND, *WIND_MODELS.parameter_specs()),
               (_check_window,))
