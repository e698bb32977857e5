"""The lockstep core contract (``interfaces.LockstepCore``): a core class is checked when the
node table's core is built, and one that lacks a member of the contract is refused in one
line naming what it lacks; ``CoreBase`` gives the optional hooks their defaults."""
from __future__ import annotations

from dataclasses import replace
from typing import Any, Mapping

import pytest

from quad_common import graph
from quad_common.interfaces import CoreBase, CoreError, LockstepCore, check_core


class Echo(CoreBase):
    """A core with ``step`` only: every optional hook from ``CoreBase``."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.params = params

    def step(self, k: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        return {'echo': k}


class NoStep(CoreBase):
    """Forgot ``step``."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        pass


class Bare:
    """Has ``step`` but none of the hooks (does not derive from ``CoreBase``)."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        pass

    def step(self, k: int, inputs: Mapping[str, Any]) -> dict[str, Any]:
        return {}


class Leading(Echo):
    """A core with lead outputs."""

    def lead(self, k: int) -> dict[str, Any]:
        return {'lead': k}


def _spec(cls: type, source: bool = False) -> graph.NodeSpec:
    base = graph.PLANT if source else graph.WIND
    return replace(base, core=f'{__name__}:{cls.__name__}')


def test_a_core_with_step_alone_keeps_the_contract_with_the_defaults():
    core = graph.build_core(_spec(Echo), {})
    assert isinstance(core, LockstepCore)
    assert core.step(3, {}) == {'echo': 3}
    assert core.failure is None and not core.takes_updates
    assert core.covariances('odometry') is None and core.lead(0) == {}
    core.update({})         # no run-time changes: nothing happens, nothing fails


@pytest.mark.parametrize('cls, lacks', [
    (NoStep, 'step'),
    (Bare, 'lead, update, covariances, takes_updates, failure'),
])
def test_a_core_that_lacks_a_member_is_refused_when_built_in_one_line(cls, lacks):
    with pytest.raises(CoreError) as err:
        graph.build_core(_spec(cls), {})
    message = str(err.value)
    assert '\n' not in message
    assert message == (f'node wind: core {__name__}.{cls.__name__} lacks {lacks} of '
                       'quad_common.interfaces.LockstepCore (derive from CoreBase for the '
                       'optional hooks)')


def test_the_core_of_a_node_with_lead_outputs_must_have_its_own_lead():
    with pytest.raises(CoreError, match=r'^node plant: .*Echo lacks lead \(its node has lead '
                                        r'outputs\)'):
        graph.core_class(_spec(Echo, source=True))
    assert graph.core_class(_spec(Leading, source=True)) is Leading
    check_core(Leading, 'x', lead=True)


def test_a_node_without_a_core_has_none_to_build():
    with pytest.raises(ValueError, match='node recorder has no lockstep core'):
        graph.build_core(graph.RECORDER, {})
