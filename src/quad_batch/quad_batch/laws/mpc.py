"""The closed-form first move of ``quad_control.mpc.LinearMPC`` for G models x B cases.

The scalar hot path (``LinearMPC.first_move``, single input, 2 or 3 states) is, with the
factored gains ``(lam_i, c_i0, .., c_i(n-1))`` of its ``L = Nu`` terms::

    total = 0.0
    for i in range(L):  total += (c_i0 x0 + c_i1 x1 [+ c_i2 x2]) / (b^2 lam_i + 1)
    return -b * total          (b == 1 and n == 2: the divisors are made once, -total)

Here the gains of every model and case sit in (n, L, G, B) and (L, G, B) arrays; one step
forms all the terms at once, in the scalar's operation order, and sums them term by term,
``((0.0 + q_0) + q_1) + ...``, which is the scalar loop exactly.  Not ``np.add.reduce``: it
adds an outer axis in index order only while another axis is longer than 1; with one model
and one case (G = B = 1) the terms are contiguous and numpy sums them pairwise (eight
partial sums from ten terms on), which moved the paper anchor by a few ulp.

The gains are the scalar ``LinearMPC``'s own (built per case at construction, cached by
``quad_control.mpc``).  Cases with shorter control horizons get trailing terms with
``c = 0`` and ``lam = 0``: each adds ``(+-0) / 1`` to a sum that starts at +0.0, which leaves
every finite sum unchanged bit for bit (a round-to-nearest sum is -0.0 only when both terms
are, and the running sum never is), so mixed horizons are exact for finite inputs.  (An
infinite state would make a padded term ``0 * inf = nan`` where the scalar gives +-inf.)
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from quad_control.mpc import LinearMPC


class BatchedFirstMove:
    """First moves of ``models[g][b]`` (single-input ``LinearMPC``s, 2 or 3 states)."""

    def __init__(self, models: Sequence[Sequence[LinearMPC]]) -> None:
        groups = len(models)
        cases = len(models[0])
        n = models[0][0].n
        if any(len(g) != cases for g in models):
            raise ValueError('every model group needs one MPC per case')
        for group in models:
            for mpc in group:
                if mpc.m != 1 or mpc.n != n or n not in (2, 3):
                    raise ValueError('batched MPC: single-input models of 2 or 3 states, '
                                     'all of one size')
        terms = max(len(mpc._terms) for group in models for mpc in group)
        self.n, self.terms, self.groups, self.cases = n, terms, groups, cases
        self.coef = np.zeros((n, terms, groups, cases))
        self.lam = np.zeros((terms, groups, cases))
        for g, group in enumerate(models):
            for b, mpc in enumerate(group):
                for i, (lam, *row) in enumerate(mpc._terms):
                    self.lam[i, g, b] = lam
                    self.coef[:, i, g, b] = row
        # b = 1: the scalar's divisor (b * b) lam + 1.0 with b * b = 1.0, made once
        self.unit_div = 1.0 * self.lam + 1.0
        shape = (terms, groups, cases)
        self._num = np.empty(shape)
        self._tmp = np.empty(shape)

    def _numerators(self, x: Sequence[np.ndarray]) -> np.ndarray:
        """``c_i0 x0 + c_i1 x1 [+ c_i2 x2]`` of every term, left to right."""
        num, tmp, coef = self._num, self._tmp, self.coef
        np.multiply(coef[0], x[0], out=num)
        for k in range(1, self.n):
            np.multiply(coef[k], x[k], out=tmp)
            num += tmp
        return num

    def first_move(self, x: Sequence[np.ndarray], b: np.ndarray) -> np.ndarray:
        """``LinearMPC.first_move(x, b)`` per model and case: ``x[k]`` (G, B) (or (B,) for
        one group), ``b`` broadcastable to (G, B); returns (G, B)."""
        num = self._numerators(x)
        den = self._tmp
        np.multiply(b * b, self.lam, out=den)
        den += 1.0
        num /= den
        total = _in_order(num)
        return np.multiply(np.negative(b), total, out=total)

    def first_move_unit(self, x: Sequence[np.ndarray]) -> np.ndarray:
        """``LinearMPC.first_move(x)`` with ``b = 1`` (2 states): ``-sum(num / div)``."""
        if self.n != 2:
            raise ValueError('the b = 1 path of LinearMPC is the 2-state one')
        num = self._numerators(x)
        num /= self.unit_div
        total = _in_order(num)
        return np.negative(total, out=total)


def _in_order(terms: np.ndarray) -> np.ndarray:
    """``((0.0 + t_0) + t_1) + ...`` over the first axis (a new array)."""
    total = terms[0] + 0.0
    for i in range(1, len(terms)):
        total += terms[i]
    return total
