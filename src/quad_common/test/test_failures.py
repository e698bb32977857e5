"""``failures.describe``: the one failure text of an exception (sweep table, batched engine,
study scripts), so the two engines' error columns can be compared as strings."""
from __future__ import annotations

import inspect

from quad_common.failures import describe


def _raise() -> None:
    raise ValueError('bad gain')


def test_describe_names_type_message_and_the_raising_line():
    line = inspect.getsourcelines(_raise)[1] + 1
    try:
        _raise()
    except ValueError as exc:
        assert describe(exc) == f'ValueError: bad gain (test_failures.py:{line})'


def test_describe_of_an_exception_never_raised_has_no_place():
    assert describe(KeyError('x')) == "KeyError: 'x'"
