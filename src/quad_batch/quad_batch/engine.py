"""The batched closed loop: B cases of ``quad_bringup.loop.run`` at once.

Step ``k`` runs what the scalar loop runs, in ``graph.STEP_ORDER`` (wind, reference,
position controller, attitude controller, plant), each core over the whole batch: the
plant's lead (ground truth, the sensor's odometry, each viewed once as a ``Measurement``),
then the cores, then the rows of every step topic are kept (``record=True``: per-case
``RunRecord`` s equal to the scalar loop's) and the streaming metrics updated.  A case whose
plant fails at step ``k`` keeps its rows up to ``k`` (as the scalar loop breaks there) and is
parked: its plant is reset to the initial state and its later rows are ignored.

``run(cases)`` takes one scenario parameter mapping per case (what ``loop.run`` takes),
groups the cases into batches of one structure (``group_key``: the laws, the sensor and wind
models, the plant's optional terms, the step count; numbers may differ freely) and returns a
``CaseResult`` per case, in order.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from quad_common import graph, topics
from quad_common.failures import describe
from quad_common.layouts import MessageError
from quad_common.measurement import measure as scalar_measure
from quad_common.records import RunRecord
from quad_common.samples import AttitudeSetpoint, ReferenceSample
from quad_common.steps import step_count
from quad_control.reference_core import ReferenceCore
from quad_kernels import layout

from . import adapter, kernels
from .measurement import measure
from .metrics import StreamingMetrics
from .mixed import MixedLaw
from .observers import BatchAttitudeCore, BatchPositionCore
from .plant import BatchPlant, PlantStructure, plant_configs
from .sensors import batch_sensor, batched_sensor
from .unique import Broadcast
from .wind import batch_wind, window_steps

Array = np.ndarray
Params = Mapping[str, Mapping[str, Any]]

#: Record columns per step topic, in the scalar loop's order.
TOPIC_FIELDS = {t.key: t.fields for t in topics.STEP_TOPICS}
_EXPECTED_ORDER = ('wind', 'reference', 'position_controller', 'attitude_controller', 'plant')
if tuple(s.name for s in graph.STEP_ORDER) != _EXPECTED_ORDER:   # pragma: no cover
    raise ImportError(f'graph.STEP_ORDER is {[s.name for s in graph.STEP_ORDER]}, the batched '
                      f'loop runs {_EXPECTED_ORDER}: update quad_batch.engine')


@dataclass
class CaseResult:
    """One case of a batch: how it ended, its metrics and (``record=True``) its record."""

    #: the plant's failure (the scalar loop's ``meta['run']['failure']``), or None
    failure: str | None
    #: an exception the scalar loop would have raised (the case is an 'error'), or None
    error: str | None
    #: integration steps N of the run
    steps: int
    #: rows per step topic (N + 1, or up to the failure step)
    rows: int
    metrics: dict[str, Any] = field(default_factory=dict)
    record: RunRecord | None = None
    #: the batch's wall time divided by its size
    wall_time: float = 0.0


def _laws() -> tuple[dict[str, Any], dict[str, Any]]:
    """The batched position and attitude laws in force (``laws.current``)."""
    from quad_control.laws import ATTITUDE_LAWS, POSITION_LAWS

    from .laws import (
        BATCHED_ATTITUDE_LAWS,
        BATCHED_POSITION_LAWS,
        MIRRORED_ATTITUDE_LAWS,
        MIRRORED_POSITION_LAWS,
    )
    from .mirrors import current
    return (current(BATCHED_POSITION_LAWS, POSITION_LAWS, MIRRORED_POSITION_LAWS),
            current(BATCHED_ATTITUDE_LAWS, ATTITUDE_LAWS, MIRRORED_ATTITUDE_LAWS))


def group_key(params: Params, mix: bool = False) -> tuple:
    """What must be equal across the cases of one batch.

    ``mix`` False: one law pair (and MPC solver), sensor model (and latency) and plant
    structure per batch.
    ``mix`` True: only what the batch's shared code needs equal; the batched laws, the
    batched sensor models and the plant's drag terms may differ per case (``MixedLaw``,
    ``sensors.BatchMixed``, ``BatchPlant``'s per-case drag masks: the same floats)."""
    plant = params['plant']
    n = step_count(plant['duration'], plant['time_step'])
    sensor = plant['sensor_model']
    structure = PlantStructure.of(plant_configs([plant])[0])
    sensor_key: Any
    if mix:
        sensor_key = 'batched' if batched_sensor(sensor) else sensor
        plant_key: Any = structure.batch_key()
        law_key = _law_key(params)
    else:
        sensor_key = (sensor,)
        if sensor == 'noisy':
            sensor_key += (int(plant['sensor_latency_steps']), plant['sensor_latency_scope'])
        plant_key = structure
        law_key = (*_law_names(params), _closed_form(params['position_controller']),
                   _closed_form(params['attitude_controller']))
    wind = params['wind']
    wind_key: tuple = (wind['wind_model'],)
    if wind['wind_model'].startswith('dryden'):
        wind_key += (window_steps(wind, n),)
    return (n, plant['time_step'], plant_key, sensor_key, wind_key, *law_key,
            params['wind']['time_step'], params['reference']['time_step'])


def _law_key(params: Params) -> tuple:
    """The laws' part of ``group_key``: batched laws mix in one batch (``MixedLaw``: each
    law steps its own columns), so they share one key; a law flown per case through the
    adapter, or the MPC's scalar-only solver, keeps a batch of its own."""
    pos_laws, att_laws = _laws()
    pos, att = params['position_controller'], params['attitude_controller']
    pos_name, att_name = pos['position_controller'], att['attitude_controller']
    return ('batched' if pos_name in pos_laws and _closed_form(pos) else pos_name,
            'batched' if att_name in att_laws and _closed_form(att) else att_name)


def _closed_form(node_params: Mapping[str, Any]) -> bool:
    """Whether a controller node's MPC (if it has one) is the batched closed form; the OSQP
    variant flies per case through the adapter."""
    return node_params.get('mpc_solver', 'closed_form') == 'closed_form'


def _law_names(params: Params) -> tuple[str, str]:
    """The position and attitude law names of a case."""
    return (params['position_controller']['position_controller'],
            params['attitude_controller']['attitude_controller'])


def groups(cases: Sequence[Params], batch_size: int | None = None, mix: bool = False
           ) -> list[list[int]]:
    """Case indices grouped by ``group_key`` (first-seen order), split to ``batch_size``."""
    by: dict[tuple, list[int]] = {}
    for i, p in enumerate(cases):
        by.setdefault(group_key(p, mix), []).append(i)
    out: list[list[int]] = []
    for idx in by.values():
        # the cases of one law pair consecutive (first-seen order), so MixedLaw's blocks
        laws: dict[tuple[str, str], int] = {}
        for i in idx:
            laws.setdefault(_law_names(cases[i]), len(laws))
        idx = sorted(idx, key=lambda i: laws[_law_names(cases[i])])
        size = batch_size or len(idx)
        out.extend(idx[a:a + size] for a in range(0, len(idx), size))
    return out


def run(cases: Sequence[Params], *, record: bool = False, batch_size: int | None = None,
        mix: bool = False) -> list[CaseResult]:
    """Fly every case; results in the order of ``cases``.  A case the scalar loop would
    refuse (its cores raise when built, e.g. an unstable observer) is an error of its own, and
    so is a case whose part raises mid-run (``_run_split``); the other cases fly.
    ``mix``: batches of different laws, sensors and drag terms (``group_key``), larger and
    so cheaper per case-step; the same floats either way."""
    results: list[CaseResult | None] = [None] * len(cases)
    for idx in groups(cases, batch_size, mix):
        group = [cases[i] for i in idx]
        try:
            batch = run_batch(group, record=record)
        except Exception:  # noqa: BLE001 - find the cases that raise, fly the others
            batch = _run_checked(group, record)
        for i, r in zip(idx, batch):
            results[i] = r
    return [r for r in results if r is not None]


def _run_split(cases: Sequence[Params], record: bool, raised: bool = False
               ) -> list[CaseResult]:
    """``run_batch`` of cases whose cores build; a batch in which a part raises mid-run (a
    user's reference undefined after some time, a law) is flown again in halves until the
    case that raises is alone, so that its exception, as the scalar loop raises it, is its
    error and the other cases fly (a case's floats do not depend on its batch).  One such
    case costs about twice the batch, not a batch per case.  ``raised``: these cases just
    raised together (split them at once)."""
    if not (raised and len(cases) > 1):
        try:
            return run_batch(cases, record=record)
        except Exception as exc:  # noqa: BLE001 - recorded as the case's error
            if len(cases) == 1:
                n = step_count(cases[0]['plant']['duration'], cases[0]['plant']['time_step'])
                return [CaseResult(None, describe(exc), n, 0)]
    half = len(cases) // 2
    return _run_split(cases[:half], record) + _run_split(cases[half:], record)


def _odometry_error(truth: Array, odometry: Array, k: int) -> str:
    """The scalar loop's error for a case whose rows the batched ``measure`` flagged: the
    scalar ``measure`` of the truth, then of the odometry (the loop's order), as raised."""
    for row in (truth, odometry):
        try:
            scalar_measure(row.tolist())
        except MessageError as exc:
            return describe(exc)
    return f'MessageError: odometry is non-finite, not unit or its rates overflow at step {k}'


def _scalar_build_error(params: Params) -> str | None:
    """What building the scalar loop's cores of a case raises (None: nothing)."""
    try:
        for spec in graph.LOCKSTEP_NODES:
            graph.build_core(spec, params[spec.name])
    except Exception as exc:  # noqa: BLE001 - recorded as the case's error
        return describe(exc)
    return None


def _run_checked(cases: Sequence[Params], record: bool) -> list[CaseResult]:
    """``_run_split`` of the cases whose scalar cores build; the others are errors."""
    n = step_count(cases[0]['plant']['duration'], cases[0]['plant']['time_step'])
    errors = [_scalar_build_error(c) for c in cases]
    good = [i for i, e in enumerate(errors) if e is None]
    out = [CaseResult(None, e, n, 0) if e is not None else None for e in errors]
    if good:
        # all of them built: the batch raised mid-run, so split it at once
        flown = _run_split([cases[i] for i in good], record, raised=len(good) == len(cases))
        for i, r in zip(good, flown):
            out[i] = r
    return [r for r in out if r is not None]


class _Lead:
    """The plant's lead outputs of a step: ground truth and odometry rows and their views.
    With the lead kernel, the truth's view is a ``quad_kernels.lead.Motion`` (its position and
    world velocity: all the loop reads of it) unless the sensor hands the truth on."""

    def __init__(self, plant: BatchPlant, sensor: Any) -> None:
        self.plant, self.sensor = plant, sensor
        #: ``quad_kernels.lead`` when the compiled kernels are on (and the plant steps by its
        #: kernel, which makes its own rotation: the fused odometry leaves none), else None
        self._kernel = (kernels.kernel('lead') if plant.kernel_constants is not None
                        else None)

    def __call__(self, k: int) -> tuple[Array, Array, Any, Any, Array]:
        kern = self._kernel
        if kern is not None:
            # the truth's measurement is read for its position and velocity only (the wind),
            # unless the sensor hands the truth on: then it is the odometry's, made in full
            truth = layout.rows(13, self.plant.n)
            mt, bad_t = kern.truth_motion(self.plant.state, truth)
            odom = self.sensor.measure(k, truth)
            mo, bad_o = kern.measure_row(odom)
            if odom is truth:
                return truth, odom, mo, mo, bad_o
            return truth, odom, mt, mo, bad_t | bad_o
        truth = self.plant.odometry(np.empty((13, self.plant.n)))
        odom = self.sensor.measure(k, truth)
        mt, bad_t = measure(truth, self.plant.rotation_of_state())
        if odom is truth:
            return truth, odom, mt, mt, bad_t
        mo, bad_o = measure(odom)
        return truth, odom, mt, mo, bad_t | bad_o


def _reference(params: Sequence[Mapping[str, Any]]) -> Broadcast:
    return Broadcast(params, ReferenceCore, ignore=())


def _law(names: Sequence[str], params: Sequence[Mapping[str, Any]], batched: Mapping[str, Any],
         scalar: Any) -> Any:
    """The batch's law: the batched class of its one law, else the per-case adapter (a law
    without a batched class, or the OSQP solver: ``group_key`` gives those cases a batch of
    their law alone); cases of several batched laws: a ``MixedLaw`` (each law on its
    consecutive columns)."""
    if not all(_closed_form(p) for p in params):
        return scalar(names[0], params)
    if len(set(names)) > 1:
        return MixedLaw(names, params, lambda name, p: batched[name](p))
    cls = batched.get(names[0])
    return cls(params) if cls is not None else scalar(names[0], params)


def run_batch(cases: Sequence[Params], *, record: bool = False) -> list[CaseResult]:
    """Fly one batch (every case of one ``group_key``)."""
    n_cases = len(cases)
    plant_p = [c['plant'] for c in cases]
    wind_p = [c['wind'] for c in cases]
    ref_p = [c['reference'] for c in cases]
    pos_p = [c['position_controller'] for c in cases]
    att_p = [c['attitude_controller'] for c in cases]
    dt = plant_p[0]['time_step']
    n = step_count(plant_p[0]['duration'], dt)
    plant = BatchPlant(plant_configs(plant_p))
    sensor = batch_sensor(plant_p) or adapter.ScalarSensor(plant_p)
    wind = batch_wind(wind_p, n) or adapter.ScalarWind(wind_p)
    refs = _reference(ref_p)
    pos_law = _law([p['position_controller'] for p in pos_p], pos_p, _laws()[0],
                   adapter.ScalarPositionLaw)
    att_law = _law([p['attitude_controller'] for p in att_p], att_p, _laws()[1],
                   adapter.ScalarAttitudeLaw)
    position = BatchPositionCore(pos_p, pos_law)
    attitude = BatchAttitudeCore(att_p, att_law)
    lead = _Lead(plant, sensor)
    scalar_parts = [x for x in (sensor, wind, pos_law, att_law) if isinstance(x, adapter._PerCase)]

    active = np.ones(n_cases, dtype=bool)
    rows = np.full(n_cases, n + 1, dtype=np.int64)
    failure: list[str | None] = [None] * n_cases
    error: list[str | None] = [None] * n_cases
    for part in scalar_parts:       # in node order: the first core that refuses is named
        for i, msg in part.errors.items():
            if error[i] is None:
                error[i] = msg
            active[i] = False
            rows[i] = 0
    hist = ({key: np.zeros((n + 1, len(f), n_cases)) for key, f in TOPIC_FIELDS.items()}
            if record else None)
    stream = StreamingMetrics([{**c['plant'], **c['wind']} for c in cases], n, dt)
    wrench = layout.rows(6, n_cases)
    rotors = layout.rows(5, n_cases)
    start = time.perf_counter()
    with np.errstate(all='ignore'):
        for k in range(n + 1):
            if not active.any():
                break
            for part in scalar_parts:
                part.active = active
            truth, odom, mt, mo, bad = lead(k)
            bad &= active
            if bad.any():
                for j in np.flatnonzero(bad).tolist():
                    error[j] = _odometry_error(truth[:, j], odom[:, j], k)
                    rows[j] = k
                    active[j] = False
            wind_row = wind.step(k, mt.position, mt.velocity)
            ref_row: Any = refs.rows(lambda core: core.step(k, {})['reference'])
            ref = ReferenceSample(*ref_row)
            setpoint, pos_obs = position.step(mo, ref)
            command, att_obs = attitude.step(mo, AttitudeSetpoint(*setpoint))
            control = command.control
            zeros = np.zeros(n_cases)
            control_row = (zeros, zeros, control[0], control[1], control[2], control[3])
            plant.step(control, np.array(wind_row[:3]), wrench, rotors, integrate=k < n)
            for part in scalar_parts:
                for i, msg in part.errors.items():
                    if active[i]:
                        error[i] = msg
                        rows[i] = k
                        active[i] = False
            values = {'ground_truth': truth, 'odometry': odom, 'wind_wrench': wrench,
                      'rotor_speeds': rotors, 'wind_velocity': wind_row, 'reference': ref_row,
                      'attitude_setpoint': setpoint, 'position_observer': pos_obs,
                      'control': control_row, 'attitude_observer': att_obs}
            if hist is not None:
                for key, h in hist.items():
                    h[k] = values[key]
            stream.step(k, values, active)
            if k < n:
                failed, reasons = plant.check()
                failed &= active
                for j in np.flatnonzero(failed).tolist():
                    failure[j] = (f'vehicle diverged at step {k + 1} (t = {(k + 1) * dt:.2f} s): '
                                  f'{reasons[j]}')
                    rows[j] = k + 1
                    active[j] = False
                    plant.reset_case(j)
    wall = time.perf_counter() - start
    per_case = wall / n_cases
    out = []
    metrics = stream.finish(rows, per_case)
    for i in range(n_cases):
        rec = None
        if hist is not None and error[i] is None:
            rec = RunRecord(meta={'run': {'wall_time': per_case, 'failure': failure[i],
                                          'steps': n}})
            stamps = np.arange(int(rows[i]), dtype=float) * float(dt)
            stamps.flags.writeable = False
            for key, h in hist.items():
                rec.stamps[key] = stamps
                rec.data[key] = np.ascontiguousarray(h[:rows[i], :, i])
        # a case that raised has no metrics (the scalar loop gives none)
        out.append(CaseResult(failure[i], error[i], n, int(rows[i]),
                              metrics[i] if error[i] is None else {}, rec, per_case))
    return out


def scenario_cases(params: Iterable[Params]) -> list[Params]:
    """The cases as a list (a convenience for callers holding a generator)."""
    return list(params)
