"""Parameter specs: name, default, range, unit, meaning; and named groups of them.

Each parameter is declared once, as a ``ParamSpec``, next to the code that reads it: the
vehicle constants (Table 1 of Lv, Yang, Chai, CCC 2019) and the lockstep settings every node
shares are here; a role's own parameters live with the role (the plant's in ``quad_sim``,
Table 2's MPC weights with the ESO-MPC laws in ``quad_control``, ...), gathered into named
``ParameterGroup``s that the node table (``graph``) assigns to nodes.  The ROS nodes declare
them with ``ParameterDescriptor``s, the no-ROS loop validates YAML against the same specs,
and docs/parameters.md's table is generated from them.

No ROS import: this module is shared by the pure cores, the nodes and the offline tools.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Collection, Iterable, Mapping, Sequence

from .steps import step_count

_FLOAT_LIST = 'float_list'


class ParameterError(ValueError):
    """An invalid parameter value; the message names the parameter, value and allowed range."""

    def __init__(self, name: str, value: Any, allowed: str) -> None:
        super().__init__(f"invalid parameter '{name}' = {value!r}: allowed {allowed}")
        self.name = name
        self.value = value
        self.allowed = allowed


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: type is 'float', 'int', 'bool', 'str' or 'float_list'."""

    name: str
    default: Any
    description: str
    unit: str = ''
    type: str = 'float'
    low: float | None = None
    high: float | None = None
    #: allowed strings: a tuple, or a live view such as a registry's names
    choices: Collection[str] = ()
    length: int | None = None  # for float_list: required length (None = any)
    #: may be set at run time through the parameter services (a controller gain); else fixed
    mutable: bool = False

    def allowed(self) -> str:
        """Human-readable allowed range, used in error messages and docs/parameters.md."""
        if self.choices:
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        if self.type == 'bool':
            return 'true or false'
        if self.type == 'str':
            return 'a string'
        lo = '-inf' if self.low is None else f'{self.low:g}'
        hi = 'inf' if self.high is None else f'{self.high:g}'
        rng = f'[{lo}, {hi}]'
        if self.type == _FLOAT_LIST:
            n = f'{self.length} ' if self.length is not None else ''
            return f'a list of {n}finite numbers, each in {rng}'
        if self.type == 'int':
            return f'an integer in {rng}'
        return f'a finite number in {rng}'

    def validate(self, value: Any) -> Any:
        """Return ``value`` coerced to the spec's type, or raise ParameterError."""
        if self.type == 'bool':
            if isinstance(value, bool):
                return value
            raise ParameterError(self.name, value, self.allowed())
        if self.type == 'str':
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                raise ParameterError(self.name, value, self.allowed())
            return value
        if self.type == _FLOAT_LIST:
            if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
                raise ParameterError(self.name, value, self.allowed())
            items = list(value)
            if self.length is not None and len(items) != self.length:
                raise ParameterError(self.name, value, self.allowed())
            return tuple(self._number(v, value) for v in items)
        if self.type == 'int':
            if isinstance(value, bool) or not isinstance(value, int):
                if isinstance(value, float) and value.is_integer():
                    value = int(value)
                else:
                    raise ParameterError(self.name, value, self.allowed())
            self._check_range(value, value)
            return int(value)
        return self._number(value, value)

    def _number(self, v: Any, whole: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ParameterError(self.name, whole, self.allowed())
        try:
            v = float(v)
        except OverflowError:  # an int beyond the float range
            raise ParameterError(self.name, whole, self.allowed()) from None
        if not math.isfinite(v):
            raise ParameterError(self.name, whole, self.allowed())
        self._check_range(v, whole)
        return v

    def _check_range(self, v: float, whole: Any) -> None:
        if (self.low is not None and v < self.low) or (self.high is not None and v > self.high):
            raise ParameterError(self.name, whole, self.allowed())


def float_spec(name, default, description, unit='', low=None, high=None, mutable=False):
    return ParamSpec(name, float(default), description, unit, 'float', low, high,
                     mutable=mutable)


def int_spec(name, default, description, unit='', low=None, high=None):
    return ParamSpec(name, int(default), description, unit, 'int', low, high)


def bool_spec(name, default, description, mutable=False):
    return ParamSpec(name, bool(default), description, '', 'bool', mutable=mutable)


def str_spec(name, default, description, choices=()):
    return ParamSpec(name, default, description, '', 'str',
                     choices=choices if not isinstance(choices, (list, tuple)) else tuple(choices))


def list_spec(name, default, description, unit='', low=None, high=None, length=None,
              mutable=False):
    return ParamSpec(name, tuple(float(x) for x in default), description, unit, _FLOAT_LIST,
                     low, high, length=length, mutable=mutable)



_f, _i, _b, _s, _l = float_spec, int_spec, bool_spec, str_spec, list_spec

_LAMBDA = 3.2e-5
_MU = 8.721e-7
_RHO = 1.293
_AREA = 0.01

# --- Table 1 of the paper (with SPEC.md section 2 fixes) -------------------------------------
VEHICLE = (
    _f('mass', 0.74, 'vehicle mass m (Table 1)', 'kg', 1e-3, 1e3),
    _f('arm_length', 0.21, 'rotor distance from the centre l (Table 1)', 'm', 1e-3, 10.0),
    _f('rotor_area', _AREA, 'propeller disk area A (Table 1)', 'm^2', 1e-5, 10.0),
    _f('inertia_xx', 0.004, 'roll inertia Ix (Table 1)', 'kg m^2', 1e-6, 1e3),
    _f('inertia_yy', 0.004, 'pitch inertia Iy (Table 1)', 'kg m^2', 1e-6, 1e3),
    _f('inertia_zz', 0.0084, 'yaw inertia Iz (Table 1 prints "Iy"; it is Iz)', 'kg m^2', 1e-6, 1e3),
    _f('rotor_inertia', 7.321e-5, 'rotor inertia Ip about its axis (Table 1)', 'kg m^2', 0.0, 1.0),
    _f('thrust_coefficient', _LAMBDA, 'rotor thrust coefficient lambda, fT = lambda w^2 (Table 1)',
       'N s^2', 1e-9, 1.0),
    _f('torque_coefficient', _MU, 'rotor drag-torque coefficient mu, MT = mu w^2 (Table 1)',
       'N m s^2', 0.0, 1.0),
    _f('wind_torque_coefficient', 2.0 * _RHO * _AREA * _MU / _LAMBDA,
       'k_drag of Mr = k_drag Vhat^2; default 2 rho A mu / lambda so that still air gives zero '
       'wind torque (Table 1 prints 0.03, inconsistent with mu; SPEC section 3)',
       'N s^2/m', 0.0, 10.0),
    _f('gravity', 9.81, 'gravitational acceleration g (Table 1)', 'm/s^2', 0.0, 100.0),
    _f('air_density', _RHO, 'air density rho (Table 1)', 'kg/m^3', 1e-3, 10.0),
    _f('max_rotor_speed', 480.0, 'rotor speed limit w_max (about 2x the 238 rad/s hover speed; '
       'not in Table 1)', 'rad/s', 1.0, 1e4),
)

#: What every lockstep node declares: the step period, the run length, the input watchdog.
LOCKSTEP = (
    _f('time_step', 0.01, 'integration and control period dt (Table 2)', 's', 1e-4, 0.1),
    _f('duration', 40.0, 'simulated time of a run (paper: 40 s)', 's', 0.0, 1e6),
    _f('input_timeout', 2.0, 'wall time to wait for an input before logging what is missing',
       's', 0.01, 1e4),
    _b('keep_alive', False, 'after the last step stay up, idle and silent, instead of exiting 0'),
    _s('sync', 'lockstep', "'lockstep': act on step k once every input stamped k is in (exact, "
       "deterministic); 'free': the plant steps every dt paced by real_time_factor (> 0) "
       'holding the latest control and wind, the other nodes run on a timer at 1/dt on their '
       'clock with the newest input of each topic (not deterministic)', ('lockstep', 'free')),
    _f('max_input_age', 0.1, "sync: free: an odometry older than this (node clock) is counted "
       'and logged, and a controller holds a safe command (hover thrust, level attitude)',
       's', 1e-3, 1e4),
    _f('startup_timeout', 60.0, 'wall time a node waits for its graph at start-up (its '
       'inputs\' publishers, its outputs\' subscribers) before it gives up with exit 1 and one '
       'line saying what it waited for (0 = for ever)', 's', 0.0, 1e6),
)


#: The run's seed: the wind model's turbulence and the sensor noise (each its own stream).
SEED = _i('seed', 1, "seed of the run (turbulence; sensor noise from a stream of its own)", '',
          0, 2**32 - 1)


def specs_by_name(specs: Sequence[ParamSpec]) -> dict[str, ParamSpec]:
    """Index a spec sequence by parameter name."""
    return {s.name: s for s in specs}


def defaults(specs: Sequence[ParamSpec]) -> dict[str, Any]:
    """Default values of ``specs`` by name."""
    return {s.name: s.default for s in specs}


def resolve(specs: Sequence[ParamSpec], values: Mapping[str, Any],
            strict: bool = False) -> dict[str, Any]:
    """Defaults overlaid with validated ``values``; unknown names raise if ``strict``."""
    index = specs_by_name(specs)
    out = defaults(specs)
    for name, value in values.items():
        spec = index.get(name)
        if spec is None:
            if strict:
                raise ParameterError(name, value, 'a declared parameter name')
            continue
        out[name] = spec.validate(value)
    return out


CrossCheck = Callable[[Mapping[str, Any]], None]


@dataclass(frozen=True)
class ParameterGroup:
    """Named specs with the cross-checks that involve several of them.

    ``specs`` and ``checks`` are callables so that a group can follow a registry whose
    implementations (and their parameters) are added at run time.
    """

    name: str
    specs: Callable[[], Sequence[ParamSpec]]
    checks: Callable[[], Sequence[CrossCheck]] = lambda: ()


_GROUPS: dict[str, ParameterGroup] = {}


def register_group(name: str, specs: Sequence[ParamSpec] | Callable[[], Sequence[ParamSpec]],
                   checks: Sequence[CrossCheck] | Callable[[], Sequence[CrossCheck]] = ()
                   ) -> ParameterGroup:
    """Register (or replace, on re-import) the group ``name``."""
    spec_fn = specs if callable(specs) else (lambda s=tuple(specs): s)
    check_fn = checks if callable(checks) else (lambda c=tuple(checks): c)
    group = _GROUPS[name] = ParameterGroup(name, spec_fn, check_fn)
    return group


def group(name: str) -> ParameterGroup:
    """The registered group ``name`` (its package must have been imported)."""
    try:
        return _GROUPS[name]
    except KeyError:
        raise KeyError(f'parameter group {name!r} is not registered (is the package that '
                       'defines it imported?)') from None


def check_at_least_one_step(values: Mapping[str, Any]) -> None:
    """A run has at least one step: duration >= time_step (a run of 0 steps never ends)."""
    if step_count(values['duration'], values['time_step']) < 1:
        raise ParameterError('duration', values['duration'],
                             f"at least one step: >= time_step = {values['time_step']:g} s")


register_group('vehicle', VEHICLE)
register_group('lockstep', LOCKSTEP, (check_at_least_one_step,))


#: The largest observer bandwidth per step, w0 dt (SPEC section 6: the closed loop was seen
#: to diverge at w0 dt = 1.2 although the observer alone is stable there, well before
#: |eig| = 1); the parameter check and ``quad_control.eso`` both refuse more.
MAX_OBSERVER_BANDWIDTH_STEP = 0.5


def check_observer_bandwidth(name: str, values: Mapping[str, Any]) -> None:
    """Refuse w0 dt > ``MAX_OBSERVER_BANDWIDTH_STEP``."""
    w0, dt = values[name], values['time_step']
    limit = MAX_OBSERVER_BANDWIDTH_STEP
    if w0 * dt > limit:
        raise ParameterError(name, w0, f'w0 * time_step <= {limit:g}, i.e. w0 <= '
                             f'{limit / dt:g} rad/s at time_step = {dt:g} s')


def check_horizons(values: Mapping[str, Any], pairs: Iterable[tuple[str, str]]) -> None:
    """A control horizon may not exceed its prediction horizon."""
    for n2, nu in pairs:
        if values[nu] > values[n2]:
            raise ParameterError(nu, values[nu], f'an integer in [1, {n2} = {values[n2]}]')


def check_ordered(values: Mapping[str, Any], low: str, high: str, unit: str,
                  strict: bool = True) -> None:
    """``values[high]`` must exceed (``strict``) or equal ``values[low]``."""
    lo, hi = values[low], values[high]
    if hi < lo or (strict and hi == lo):
        relation = '>' if strict else '>='
        raise ParameterError(high, hi, f'a value {relation} {low} = {lo:g} {unit}'.rstrip())
