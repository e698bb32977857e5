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

#: Tests whose outcome depends on wall-clock timing (DDS discovery order, signals and process
#: deaths, real-time pacing, start-up and input timeouts): a file, or ``file::test`` for
#: part of one.  Under two xdist workers (``--dist loadgroup``) they all run on one worker,
#: one at a time, so two of them never load the machine together; every other test
#: (lockstep graphs included: their floats do not depend on timing) goes to whichever worker
#: is free.
TIMING_TESTS = frozenset({
    'src/quad_recording/test/test_recorder.py',
    'src/quad_recording/test/test_tf_and_qos.py',
    'src/quad_viz/test/test_visualizer_node.py',
    'tests/test_bag_integrity.py',
    'tests/test_dds_localhost.py',
    'tests/test_faults.py',
    'tests/test_free_running.py',
    'tests/test_full_disk.py',
    'tests/test_graph.py',
    'tests/test_launcher_faults.py',
    'tests/test_live_tf.py',
    # test_own_node.py but its README commands (three lockstep runs of the paper scenario)
    'tests/test_own_node.py::test_a_timer_driven_controller_hovers_the_free_running_plant',
    'tests/test_own_node.py::test_gains_change_at_run_time_from_the_next_step_and_constants_stay',
    'tests/test_own_node.py::test_a_node_started_alone_gives_up_after_its_startup_timeout',
    'tests/test_own_node.py::test_two_copies_of_one_node_started_together_leave_exactly_one',
    'tests/test_own_node.py::test_an_earlier_claim_of_a_copy_not_in_the_run_does_not_stop_the_run',
    'tests/test_own_node.py::test_a_timer_driven_replacement_is_told_to_run_free',
    'tests/test_own_node.py::test_a_node_restarted_mid_run_is_refused_in_one_line',
    'tests/test_plant_wind_nodes.py',
    'tests/test_remapped_recording.py',
    'tests/test_robustness.py',
    'tests/test_sim_clock.py',
    'tests/test_sweep.py',
})


def is_timing(path: str, function: str) -> bool:
    """Whether the test ``function`` of ``path`` (relative to the repository) is in
    ``TIMING_TESTS``."""
    return path in TIMING_TESTS or f'{path}::{function}' in TIMING_TESTS


#: How often a timing test that fails is run again (pytest-rerunfailures).  Each clean-clone
#: CI run of the suite has met about one timing race, each time in another test (discovery,
#: DDS resends, signals under load; docs/reproducibility.md lists them).  A rerun keeps such a
#: race from failing the whole suite, while a test that fails twice still fails it, and
#: pytest's summary line counts every rerun ("N rerun"), each one a race to look at.
TIMING_RERUNS = 1


def pytest_collection_modifyitems(config, items):
    """Put the tests of ``TIMING_TESTS`` in one xdist group (see there), each with
    ``TIMING_RERUNS`` reruns."""
    root = config.rootpath
    for item in items:
        if is_timing(item.path.relative_to(root).as_posix(), item.originalname):
            item.add_marker(pytest.mark.xdist_group('timing'))
            item.add_marker(pytest.mark.flaky(reruns=TIMING_RERUNS))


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
