"""Test-wide settings: DDS stays on this machine; each graph gets its own ROS domain."""
import itertools
import os

import pytest

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

_DOMAINS = itertools.count(11 + (os.getpid() % 7) * 12)


@pytest.fixture
def domain_id() -> int:
    """A ROS_DOMAIN_ID no other graph of this test session uses."""
    return next(_DOMAINS)
