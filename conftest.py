"""Test-wide settings: DDS stays on this machine; each graph gets its own ROS domain.

Graph tests take their ROS domain IDs from ``QUAD_TEST_DOMAIN_BASE`` (default 10).  A session
(or each pytest-xdist worker of one: worker k adds ``k * DOMAIN_BLOCK``, and this module
writes the shifted base back to the environment before any test module reads it) uses
``base .. base + 44``:

* ``domain_id`` cycles through ``base .. base + 19`` (each test's graph is gone before the
  next starts);
* a test that needs a second concurrent graph takes ``domain_id + 20`` (``other_domain_id``,
  ``base + 20 .. base + 39``);
* the recorder tests use ``base + 25 .. base + 34``, the cross-package tests ``base + 35 ..
  base + 39``, and launches that choose their own domain ``base + 40 .. base + 44``
  (``tests/launching.py``), ranges only tests that run one at a time share.

``make test`` runs two workers from base 10, so it uses domains 10-99, all inside the 0-101
range whose ports stay clear of Linux's ephemeral ports.  Give each concurrent ``make test``
its own base, 90 apart.
"""
import itertools
import os

import pytest

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

#: Domains one session or worker uses (see the module docstring).
DOMAIN_BLOCK = 45
#: The pytest-xdist worker index (0 without xdist).
_WORKER = int(os.environ.get('PYTEST_XDIST_WORKER', 'gw0').removeprefix('gw') or 0)
#: First ROS domain ID of this test session (or worker).
DOMAIN_BASE = int(os.environ.get('QUAD_TEST_DOMAIN_BASE', '10')) + _WORKER * DOMAIN_BLOCK
os.environ['QUAD_TEST_DOMAIN_BASE'] = str(DOMAIN_BASE)
_DOMAINS = itertools.count()


@pytest.fixture
def domain_id() -> int:
    """A ROS_DOMAIN_ID no other graph of this test session uses at the same time."""
    return DOMAIN_BASE + next(_DOMAINS) % 20


@pytest.fixture
def other_domain_id(domain_id) -> int:
    """A second domain for a test that runs two graphs at once (inside this block: a domain
    of the next worker's block would meet that worker's graphs)."""
    other = domain_id + 20
    assert DOMAIN_BASE <= other < DOMAIN_BASE + DOMAIN_BLOCK, other
    return other
