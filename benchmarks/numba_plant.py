"""The feasibility probe's kernels: the fused plant step, and an ESO-bank update.

The plant kernel is ``quad_kernels.plant`` (the probe's kernel, moved there when it
went into the engine; re-exported here under the probe's names, so the probe measures the
code the engine runs and the plant arithmetic has no fourth copy).  ``eso_update`` (the
ESO bank as a kernel, a data point of docs/numba_probe.md) is only here.

Not part of quad_batch: benchmarks/numba_plant_probe.py drives these beside BatchPlant.
"""
from __future__ import annotations

from numba import njit

from quad_kernels.plant import NC, pack  # noqa: F401 - the probe's names
from quad_kernels.plant import plant_step as step


class NumbaPlant:
    """The state and the ``step`` of a ``BatchPlant``, stepped by the kernel (in place)."""

    def __init__(self, plant, kernel=None) -> None:
        #: ``step`` here, or ``numba_plant_shared.step`` (the same arguments)
        self.kernel = step if kernel is None else kernel
        st = plant.structure
        self.n = plant.n
        self.h = plant.h
        self.constants = pack(plant)
        self.flags = (st.motor_dynamics, st.rotor_aero, st.slew_limit)
        self.state = plant.state.copy()
        self.rotor_speeds = plant.rotor_speeds.copy()

    def step(self, control, wind, wrench, rotors, integrate: bool = True) -> None:
        u1, u2, u3, u4 = control
        self.kernel(self.state, self.rotor_speeds, u1, u2, u3, u4, wind, wrench, rotors,
             self.constants, self.h, self.flags[0], self.flags[1], self.flags[2], integrate)


@njit(cache=True, error_model='numpy')
def eso_update(E, ad, gu, gy, gravity, y, bu):
    """``quad_batch.observers.BatchESOBank.update`` (the scalar ``LinearESO.update``): E
    (3, 3, B) in place from the (3, B) outputs y and applied inputs bu; ad (9, B), gu, gy,
    gravity (3, B)."""
    n = E.shape[2]
    for i in range(n):
        a0, a1, a2, a3, a4, a5, a6, a7, a8 = (ad[0, i], ad[1, i], ad[2, i], ad[3, i], ad[4, i],
                                              ad[5, i], ad[6, i], ad[7, i], ad[8, i])
        g0, g1, g2, l0, l1, l2 = gu[0, i], gu[1, i], gu[2, i], gy[0, i], gy[1, i], gy[2, i]
        for j in range(3):
            e1, e2, e3 = E[0, j, i], E[1, j, i], E[2, j, i]
            drive = bu[j, i] - gravity[j, i]
            yj = y[j, i]
            E[0, j, i] = a0 * e1 + a1 * e2 + a2 * e3 + g0 * drive + l0 * yj
            E[1, j, i] = a3 * e1 + a4 * e2 + a5 * e3 + g1 * drive + l1 * yj
            E[2, j, i] = a6 * e1 + a7 * e2 + a8 * e3 + g2 * drive + l2 * yj
