"""The guarded sim-time source (``quad_ros.sim_clock``, issue 23): which /clock messages it
takes, and that a node using it keeps what ``use_sim_time`` promises: the parameter reads
true, ``get_clock().now()`` is sim time, timers on the node's clock fire on sim time, and
no /clock content stops the node.  The graph-level test (rogue clocks injected into a
running launch) is ``test_rogue_clocks_are_rejected_and_the_run_is_bit_identical`` in
tests/test_faults.py.
"""
from __future__ import annotations

import time

import pytest
from rclpy.parameter import Parameter

from quad_ros import cdr, codecs
from quad_ros.sim_clock import ClockRejected, check_clock, guard_sim_time

DT = 0.01


def clock(sec: int, nanosec: int) -> bytes:
    return cdr.encode_clock(sec, nanosec)


#: (sec, nanosec, newest step taken, the reason it is rejected for, or None: taken)
CASES = [
    (0, 0, None, None),
    (3, 0, 299, None),
    (3, 0, 300, None),                         # the same time again: non-decreasing
    (6, 0, None, None),                        # the last step
    (-1, 0, None, 'negative'),
    (-2**31, 0, None, 'negative'),
    (2**31 - 1, 0, None, 'beyond_run'),        # huge: never taken
    (6, 10_000_000, None, 'beyond_run'),       # one step after the end
    (2, 990_000_000, 300, 'backwards'),
    (0, 5_000_000, None, 'off_grid'),
    (0, 2**32 - 1, None, 'malformed'),
    (0, 1_000_000_000, None, 'malformed'),
]


@pytest.mark.parametrize('sec, nanosec, newest, reason', CASES,
                         ids=[f'{s}.{n}-{r}' for s, n, _, r in CASES])
def test_check_clock_takes_only_steps_of_the_run(sec, nanosec, newest, reason):
    if reason is None:
        k, s, n = check_clock(clock(sec, nanosec), DT, 600, newest)
        assert (s, n) == (sec, nanosec) and k == round((sec + nanosec * 1e-9) / DT)
        return
    with pytest.raises(ClockRejected) as err:
        check_clock(clock(sec, nanosec), DT, 600, newest)
    assert err.value.reason == reason, str(err.value)


def test_truncated_bytes_are_malformed():
    with pytest.raises(ClockRejected) as err:
        check_clock(clock(1, 0)[:6], DT, 600, None)
    assert err.value.reason == 'malformed'


def test_no_known_end_takes_any_forward_step():
    assert check_clock(clock(10**6, 0), DT, None, None)[0] == 10**8


# --- a node with the guarded clock ---------------------------------------------------------
@pytest.fixture
def graph(domain_id):
    """A node with use_sim_time and the guarded clock, and a /clock publisher, on one
    events executor (the graph's default) in a context of their own."""
    import rclpy
    from rclpy.context import Context
    from rosgraph_msgs.msg import Clock

    from quad_ros.node_main import make_executor
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    node = rclpy.create_node('timed', context=ctx, parameter_overrides=[
        Parameter('use_sim_time', value=True)])
    guard = guard_sim_time(node, DT, 100)
    source = rclpy.create_node('source', context=ctx)
    pub = source.create_publisher(Clock, '/clock', 10)
    executor = make_executor(context=ctx)
    executor.add_node(node)
    executor.add_node(source)
    deadline = time.monotonic() + 10.0
    while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    assert pub.get_subscription_count() == 1
    yield node, guard, pub, executor
    executor.shutdown()
    node.destroy_node()
    source.destroy_node()
    rclpy.shutdown(context=ctx)


def publish_raw(pub, buf: bytes) -> None:
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    pub.publish(deserialize_message(buf, Clock))


def spin_for(executor, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)


@pytest.mark.ros
def test_the_guarded_clock_is_sim_time_and_drives_timers(graph):
    """/clock advancing 0..1 s in steps of 10 ms: the node's clock follows it, a 0.1 s timer
    on the node's clock fires on sim time (10 times, each at a multiple of 0.1 s of sim
    time), rclpy's own time source has no /clock subscription, and use_sim_time reads true."""
    node, guard, pub, executor = graph
    assert node.get_parameter('use_sim_time').value is True
    clock_subs = [s for s in node.subscriptions if s.topic_name == '/clock']
    assert len(clock_subs) == 1 and clock_subs[0].raw, 'rclpy\'s own /clock subscription left'
    fired: list[int] = []
    node.create_timer(0.1, lambda: fired.append(node.get_clock().now().nanoseconds))
    spin_for(executor, 0.3)
    assert fired == [], 'a sim-time timer fired on wall time'
    for k in range(101):
        publish_raw(pub, codecs.clock_bytes(k, DT))
        deadline = time.monotonic() + 2.0
        while guard.newest != k and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
        assert guard.newest == k, f'step {k} not taken'
        executor.spin_once(timeout_sec=0.0)
    spin_for(executor, 0.1)
    assert node.get_clock().now().nanoseconds == 1_000_000_000
    assert len(fired) == 10, fired
    assert all(t % 100_000_000 == 0 for t in fired), fired
    assert guard.rejected == 0


@pytest.mark.ros
def test_rogue_clocks_do_not_stop_the_node_nor_move_its_time(graph):
    """Every kind of rogue /clock after step 50: rejected and counted by reason, the node's
    clock stays at step 50 and the node keeps taking the run's own steps."""
    node, guard, pub, executor = graph
    publish_raw(pub, codecs.clock_bytes(50, DT))
    spin_for(executor, 0.2)
    assert guard.newest == 50
    rogue = {'negative': clock(-1, 0), 'beyond_run': clock(2**31 - 1, 0),
             'backwards': clock(0, 100_000_000), 'off_grid': clock(0, 505_000_000),
             'malformed': clock(0, 2**32 - 1)}
    for buf in rogue.values():
        publish_raw(pub, buf)
        spin_for(executor, 0.05)
    spin_for(executor, 0.2)
    assert guard.counts == {reason: 1 for reason in rogue}, guard.counts
    assert node.get_clock().now().nanoseconds == 500_000_000
    publish_raw(pub, codecs.clock_bytes(51, DT))
    spin_for(executor, 0.2)
    assert guard.newest == 51 and node.get_clock().now().nanoseconds == 510_000_000


@pytest.mark.ros
def test_use_sim_time_switches_at_run_time_as_with_rclpy(graph):
    """false: system time, /clock unsubscribed; true again: sim time; a non-bool: refused."""
    node, guard, _, _ = graph
    assert node.get_clock().ros_time_is_active
    node.set_parameters([Parameter('use_sim_time', value=False)])
    assert not guard.active and not node.get_clock().ros_time_is_active
    assert not [s for s in node.subscriptions if s.topic_name == '/clock']
    assert abs(node.get_clock().now().nanoseconds * 1e-9 - time.time()) < 5.0
    node.set_parameters([Parameter('use_sim_time', value=True)])
    assert guard.active and node.get_clock().ros_time_is_active
    assert len([s for s in node.subscriptions if s.topic_name == '/clock']) == 1
    result = node.set_parameters([Parameter('use_sim_time', value=1)])[0]
    assert not result.successful and guard.active
