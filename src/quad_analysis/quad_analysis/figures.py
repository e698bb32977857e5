"""Figures of one run or of several overlaid (matplotlib, Agg backend); no ROS import.

The paper's figures: ``fig5_wind`` (Dryden components u, v, w), ``fig6_path`` (3-D path and
reference), ``fig7_position`` (x, y, z against the reference), ``fig8_attitude`` (roll, pitch,
yaw against the set-point), plus ``fig9_observers`` (each LESO disturbance estimate against the
true disturbance), ``fig10_error`` (position error norm) and ``fig11_rotors`` (rotor speeds).
The wind window is shaded.  Several runs are overlaid, labelled by run name.

Call :func:`save_figures` (PNG by default, ``fmt='svg'`` for SVG) or a single ``fig*``
function, and :func:`animate` for a 3-D GIF.
"""
from __future__ import annotations

import gc
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import matplotlib

matplotlib.use('Agg')

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from quad_common import graph  # noqa: E402
from quad_common.records import TIME_KEYS_PER_SECOND, RunRecord  # noqa: E402
from quad_common.rotations import euler_from_quaternion_xyzw  # noqa: E402

from .metrics import USED_PARAMETERS, align, true_disturbance, truth_topic  # noqa: E402

_WIND_COLOUR = '#9ecae1'
_REF_STYLE = dict(color='black', linestyle='--', linewidth=1.0)


@dataclass
class Run:
    """A record with its display name and parameters (for the wind window and the inertias)."""

    name: str
    record: RunRecord
    params: Mapping[str, Any] = field(default_factory=dict)

    def param(self, key: str) -> Any:
        if key in self.params:
            return self.params[key]
        return graph.all_parameter_specs(graph.GRAPH_NODES)[key].default

    def metric_params(self) -> dict[str, Any]:
        return {k: self.param(k) for k in USED_PARAMETERS}


def as_runs(records: RunRecord | Sequence[RunRecord] | Sequence[Run],
            names: Sequence[str] | None = None,
            params: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None) -> list[Run]:
    """Normalise the figure functions' input into a list of :class:`Run`."""
    if isinstance(records, (RunRecord, Run)):
        records = [records]
    items = list(records)
    if params is None or isinstance(params, Mapping):
        plist = [params] * len(items)
    else:
        plist = list(params)
    runs = []
    for i, item in enumerate(items):
        if isinstance(item, Run):
            runs.append(item)
            continue
        assert isinstance(item, RunRecord), type(item)
        name = (names[i] if names else None) or item.meta.get('name') or f'run {i + 1}'
        given = plist[i]
        p = given if given is not None else (item.meta.get('parameters') or {})
        runs.append(Run(name, item, p))
    return runs


def _shade(ax, run: Run) -> None:
    w0, w1 = run.param('wind_start'), run.param('wind_end')
    if w1 > w0:
        ax.axvspan(w0, w1, color=_WIND_COLOUR, alpha=0.25, lw=0, label='wind window')


def _finish(fig: Figure, axes, xlabel: str = 'time [s]') -> Figure:
    axes = np.atleast_1d(axes).ravel()
    for ax in axes:
        ax.grid(True, alpha=0.3)
    for ax in axes[-2:] if len(axes) > 3 and len(axes) % 2 == 0 else axes[-1:]:
        ax.set_xlabel(xlabel)
    fig.tight_layout()
    return fig


def _legend(ax) -> None:
    handles, labels = ax.get_legend_handles_labels()
    seen: dict[str, Any] = {}
    for h, lab in zip(handles, labels):
        seen.setdefault(lab, h)
    if seen:
        ax.legend(seen.values(), seen.keys(), fontsize='small', loc='best')


def _label(run: Run, runs: Sequence[Run], what: str) -> str:
    return what if len(runs) == 1 else f'{run.name}'


def fig5_wind(runs: Sequence[Run]) -> Figure:
    """Dryden wind components u, v, w (mean-wind axes) against time (paper fig 5)."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for run in runs:
        t = run.record.stamps['wind_velocity']
        for ax, comp in zip(axes, ('u', 'v', 'w')):
            ax.plot(t, run.record.column('wind_velocity', comp), lw=0.8,
                    label=_label(run, runs, f'{comp}'))
    for ax, comp in zip(axes, ('u', 'v', 'w')):
        _shade(ax, runs[0])
        ax.set_ylabel(f'{comp} [m/s]')
        _legend(ax)
    axes[0].set_title('Dryden wind components')
    return _finish(fig, axes)


def fig6_path(runs: Sequence[Run]) -> Figure:
    """3-D path of the vehicle with the reference (paper fig 6)."""
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection='3d')
    ref = runs[0].record.columns('reference', ('x', 'y', 'z'))
    ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], label='reference', **_REF_STYLE)
    for run in runs:
        p = run.record.columns(truth_topic(run.record), ('x', 'y', 'z'))
        ax.plot(p[:, 0], p[:, 1], p[:, 2], lw=1.2, label=_label(run, runs, 'vehicle'))
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_zlabel('z [m]')
    ax.set_title('3-D path')
    ax.legend(fontsize='small')
    fig.tight_layout()
    return fig


def fig7_position(runs: Sequence[Run]) -> Figure:
    """x, y, z against the reference (paper fig 7)."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    rec0 = runs[0].record
    for ax, a in zip(axes, 'xyz'):
        _shade(ax, runs[0])
        ax.plot(rec0.stamps['reference'], rec0.column('reference', a), label='reference',
                **_REF_STYLE)
        for run in runs:
            state = truth_topic(run.record)
            ax.plot(run.record.stamps[state], run.record.column(state, a), lw=1.0,
                    label=_label(run, runs, a))
        ax.set_ylabel(f'{a} [m]')
        _legend(ax)
    axes[0].set_title('Position tracking')
    return _finish(fig, axes)


def _euler(record: RunRecord) -> np.ndarray:
    q = record.columns(truth_topic(record), ('qx', 'qy', 'qz', 'qw'))
    if not len(q):
        return np.zeros((0, 3))
    return np.column_stack(euler_from_quaternion_xyzw(q[:, 0], q[:, 1], q[:, 2], q[:, 3]))


def fig8_attitude(runs: Sequence[Run]) -> Figure:
    """Roll, pitch, yaw against the attitude set-point (paper fig 8)."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    names = (('roll', 'phi'), ('pitch', 'theta'), ('yaw', 'psi'))
    angles = [_euler(run.record) for run in runs]
    for i, (ax, (field_, sym)) in enumerate(zip(axes, names)):
        _shade(ax, runs[0])
        for run, euler in zip(runs, angles):
            rec = run.record
            ax.plot(rec.stamps['attitude_setpoint'], rec.column('attitude_setpoint', field_),
                    lw=0.9, linestyle='--',
                    label='set-point' if len(runs) == 1 else f'{run.name} set-point')
            ax.plot(rec.stamps[truth_topic(rec)], euler[:, i], lw=1.0,
                    label=_label(run, runs, sym))
        ax.set_ylabel(f'{field_} {sym} [rad]')
        _legend(ax)
    axes[0].set_title('Attitude tracking')
    return _finish(fig, axes)


def fig9_observers(runs: Sequence[Run]) -> Figure:
    """Each LESO disturbance estimate against the true disturbance (6 panels)."""
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    pos = (('x', 'dx', 0), ('y', 'dy', 1), ('z', 'dz', 2))
    att = (('roll', 'd_roll', 0), ('pitch', 'd_pitch', 1), ('yaw', 'd_yaw', 2))
    for run in runs:
        rec = run.record
        t_true = None
        for col, (topic, items, kind, unit) in enumerate((
                ('position_observer', pos, 'linear', 'm/s^2'),
                ('attitude_observer', att, 'angular', 'rad/s^2'))):
            for row, (axis, fld, k) in enumerate(items):
                ax = axes[row, col]
                # one axis of the truth at a time: the line keeps its own copy of it
                keys, truth = true_disturbance(rec, run.metric_params(), kind, k)
                if t_true is None:
                    t_true = keys / TIME_KEYS_PER_SECOND
                ax.plot(t_true, truth, color='black' if len(runs) == 1 else None,
                        lw=0.9, label='true' if len(runs) == 1 else f'{run.name} true')
                del keys, truth
                ax.plot(rec.stamps[topic], rec.column(topic, fld), lw=0.9, alpha=0.85,
                        label='estimate' if len(runs) == 1 else f'{run.name} estimate')
                ax.set_ylabel(f'{fld} [{unit}]')
    for ax in axes.ravel():
        _shade(ax, runs[0])
        _legend(ax)
    axes[0, 0].set_title('Position observers (acceleration)')
    axes[0, 1].set_title('Attitude observers (angular acceleration)')
    return _finish(fig, axes)


def fig10_error(runs: Sequence[Run]) -> Figure:
    """Position error norm |p - p_ref| against time."""
    fig, ax = plt.subplots(1, 1, figsize=(8, 3.5))
    _shade(ax, runs[0])
    for run in runs:
        state = truth_topic(run.record)
        keys, (io, ir) = align(run.record, state, 'reference')
        e = (run.record.columns(state, ('x', 'y', 'z'))[io]
             - run.record.columns('reference', ('x', 'y', 'z'))[ir])
        ax.plot(keys / TIME_KEYS_PER_SECOND, np.sqrt(np.sum(e * e, axis=1)), lw=1.0,
                label=_label(run, runs, '|e|'))
    ax.set_ylabel('position error [m]')
    ax.set_yscale('log')
    ax.set_title('Position error')
    _legend(ax)
    return _finish(fig, ax)


def fig11_rotors(runs: Sequence[Run]) -> Figure:
    """Rotor speeds w1..w4."""
    fig, axes = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    for i, ax in enumerate(axes):
        _shade(ax, runs[0])
        for run in runs:
            ax.plot(run.record.stamps['rotor_speeds'],
                    run.record.column('rotor_speeds', f'w{i + 1}'), lw=0.8,
                    label=_label(run, runs, f'w{i + 1}'))
        ax.set_ylabel(f'w{i + 1} [rad/s]')
        _legend(ax)
    axes[0].set_title('Rotor speeds')
    return _finish(fig, axes)


#: Figure file stems and their functions, in order.
FIGURES: dict[str, Callable[[Sequence[Run]], Figure]] = {
    'fig5_wind': fig5_wind,
    'fig6_path': fig6_path,
    'fig7_position': fig7_position,
    'fig8_attitude': fig8_attitude,
    'fig9_observers': fig9_observers,
    'fig10_error': fig10_error,
    'fig11_rotors': fig11_rotors,
}


def save_figures(records: RunRecord | Sequence[RunRecord] | Sequence[Run], out_dir: str | Path,
                 *, names: Sequence[str] | None = None,
                 params: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
                 fmt: str = 'png', dpi: int = 120) -> list[Path]:
    """Write every figure of ``FIGURES`` into ``out_dir`` as ``<stem>.<fmt>``; return paths."""
    runs = as_runs(records, names, params)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for stem, func in FIGURES.items():
        fig = func(runs)
        path = out / f'{stem}.{fmt}'
        fig.savefig(path, dpi=dpi, format=fmt)
        plt.close(fig)
        del fig
        # a figure is a web of reference cycles holding a copy of every plotted line: free it
        # now, not at some later collection, so the figures' memory does not pile up
        gc.collect()
        paths.append(path)
    return paths


def animate(record: RunRecord, path: str | Path, *, params: Mapping[str, Any] | None = None,
            max_frames: int = 120, fps: int = 15, dpi: int = 80) -> Path:
    """3-D GIF of the flight: reference path, trail, vehicle and the wind vector (world frame,
    drawn from the vehicle, 0.25 m per m/s).  Frames are subsampled to at most ``max_frames``
    (about 10 s for the default 120)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    run = as_runs(record, None, params)[0]
    rec = run.record
    t = rec.stamps[truth_topic(rec)]
    p = rec.columns(truth_topic(rec), ('x', 'y', 'z'))
    ref = rec.columns('reference', ('x', 'y', 'z'))
    _, (iw, io) = align(rec, 'wind_velocity', truth_topic(rec))
    wind = np.zeros_like(p)
    wind[io] = rec.columns('wind_velocity', ('vx', 'vy', 'vz'))[iw]
    frames = np.unique(np.linspace(0, len(t) - 1, min(max_frames, len(t))).astype(int))

    fig = plt.figure(figsize=(6, 5.5))
    ax = fig.add_subplot(projection='3d')
    ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], label='reference', **_REF_STYLE)
    lo = np.minimum(p.min(axis=0), ref.min(axis=0)) - 0.3
    hi = np.maximum(p.max(axis=0), ref.max(axis=0)) + 0.3
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_zlabel('z [m]')
    trail, = ax.plot([], [], [], lw=1.2, color='tab:blue', label='vehicle')
    dot, = ax.plot([], [], [], 'o', color='tab:red')
    title = ax.set_title('')
    ax.legend(loc='upper left', fontsize='small')
    scale = 0.25  # m of arrow per m/s of wind
    state: dict[str, Any] = {'quiver': None}

    def draw(i: int):
        trail.set_data_3d(p[:i + 1, 0], p[:i + 1, 1], p[:i + 1, 2])
        dot.set_data_3d(p[i:i + 1, 0], p[i:i + 1, 1], p[i:i + 1, 2])
        if state['quiver'] is not None:
            state['quiver'].remove()
        w = wind[i] * scale
        state['quiver'] = ax.quiver(p[i, 0], p[i, 1], p[i, 2], w[0], w[1], w[2],
                                    color='tab:green', linewidth=2.0)
        title.set_text(f't = {t[i]:.2f} s   |wind| = {np.linalg.norm(wind[i]):.2f} m/s')
        return trail, dot, title

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    t0 = time.perf_counter()
    anim.save(path, writer=PillowWriter(fps=fps), dpi=dpi)
    plt.close(fig)
    animate.last_seconds = time.perf_counter() - t0  # type: ignore[attr-defined]
    return path
