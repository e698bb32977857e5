"""A rogue publisher for the fault tests: joins a running graph and sends what it is told.

    python tests/injector.py MODE [--seconds S] [--count N] [--after T]
                                  [--durability transient_local] [--before]

Run with the graph's ROS_DOMAIN_ID.  It waits (at most 60 s) until the graph runs (a /clock
message stamped at or after ``--after`` seconds, default 0, arrives), then:

* ``flood``: stale step-0 duplicates of well-formed messages on /quad/control and
  /quad/wind_velocity, as fast as it can, for ``--seconds``;
* ``spoof``: copies of the odometry it receives, stamped one step ahead, ``--count`` of them;
* ``malformed``: one of each: a WrenchStamped on /quad/control stamped sec = -5, an array whose
  element 0 is 1e308, an empty Float64MultiArray, a wrong-length array with a valid stamp;
* ``future``: messages stamped t = 1e6 s on every step topic and /clock;
* ``clock``: rogue /clock messages, ``--count`` rounds of one of each kind in ``CLOCK_KINDS``
  (negative, huge, half a second behind the graph's newest clock, off the step grid, a
  nanosec field of 1e9 or more), 20 ms apart.

``--durability transient_local`` publishes with a history (depth 100, as the graph's own
publishers do), so a sink that matches later (every sink subscribes transient local to the
graph's topics) gets the messages too; ``--before`` (``flood`` and ``malformed``) does not
wait for a graph: it publishes at once (flood: ``--count`` step-0 copies per topic), prints
``published N``, and stays ``--seconds`` with its history for the graph that starts then.

It prints one line ``sent N`` and exits 0.  Uses rclpy message objects only (no project
code), as a user's stray node would.
"""
from __future__ import annotations

import argparse
import sys
import time

import rclpy
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, QoSProfile
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

WIND_FIELDS = ('t', 'vx', 'vy', 'vz', 'u', 'v', 'w')
#: The rogue clocks of the ``clock`` mode: kind -> (sec, nanosec) from the newest clock's ns.
CLOCK_KINDS = {
    'negative': lambda now: (-1, 0),
    'huge': lambda now: (2**31 - 1, 0),
    'backwards': lambda now: divmod(max(now - 500_000_000, 0), 10**9),
    'off_grid': lambda now: divmod(now + 5_000_000, 10**9),
    'nanosec': lambda now: (0, 2**32 - 1),
}


def array(labels, data) -> Float64MultiArray:
    """A Float64MultiArray laid out as the graph's publishers write it (one dimension)."""
    msg = Float64MultiArray()
    msg.data = [float(v) for v in data]
    msg.layout.dim = [MultiArrayDimension(label=','.join(labels), size=len(msg.data),
                                          stride=len(msg.data))]
    return msg


def wrench(sec: int, nanosec: int, fz: float) -> WrenchStamped:
    msg = WrenchStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    msg.header.frame_id = 'base_link'
    msg.wrench.force.z = fz
    return msg


def matched(node, pubs, seconds: float = 10.0) -> None:
    """Wait (bounded) until every publisher has a subscriber: the graph's subscriptions are
    volatile, so a message sent before the match is never delivered."""
    end = time.monotonic() + seconds
    while min(p.get_subscription_count() for p in pubs) < 1 and time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)


def clock_matched(node, pub, at_least: int) -> bool:
    """At least ``at_least`` volatile /clock subscriptions found, and ``pub`` matches every
    volatile one (a transient-local sink never matches a volatile publisher)."""
    infos = node.get_subscriptions_info_by_topic('/clock')
    volatile = [i for i in infos if i.qos_profile.durability == DurabilityPolicy.VOLATILE]
    return len(volatile) >= at_least and pub.get_subscription_count() >= len(volatile)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('mode', choices=('flood', 'spoof', 'malformed', 'future', 'clock'))
    ap.add_argument('--seconds', type=float, default=3.0)
    ap.add_argument('--count', type=int, default=3)
    ap.add_argument('--after', type=float, default=0.0,
                    help='start only once /clock has reached this simulated time (s)')
    ap.add_argument('--subscribers', type=int, default=1,
                    help='clock mode: wait (at most 10 s) until this many volatile /clock '
                         'subscribers are found and all of them matched')
    ap.add_argument('--durability', choices=('volatile', 'transient_local'),
                    default='volatile')
    ap.add_argument('--before', action='store_true',
                    help='flood, malformed: publish now, before any graph, and keep the '
                         'history for --seconds')
    args = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node('injector', namespace='quad')
    qos = QoSProfile(depth=10)
    if args.durability == 'transient_local':
        qos = QoSProfile(depth=100, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    started: list = []
    if args.before:
        return before_graph(node, args, qos)

    def on_clock(msg: Clock) -> None:
        # this node hears its own rogue clocks too: take only the graph's (within a day, on
        # the 10 ms grid of the default time_step)
        if args.after <= msg.clock.sec + msg.clock.nanosec * 1e-9 < 86400 and \
                msg.clock.nanosec < 10**9 and msg.clock.nanosec % 10**7 == 0:
            started.append(msg)

    node.create_subscription(Clock, '/clock', on_clock, qos)
    deadline = time.monotonic() + 60.0
    while not started and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    if not started:
        print(f'no graph past t = {args.after} s', file=sys.stderr)
        return 1
    sent = 0
    if args.mode == 'flood':
        control = node.create_publisher(WrenchStamped, 'control', qos)
        wind = node.create_publisher(Float64MultiArray, 'wind_velocity', qos)
        matched(node, (control, wind))
        end = time.monotonic() + args.seconds
        c0, w0 = wrench(0, 0, 7.26), array(WIND_FIELDS, (0.0,) * 7)
        while time.monotonic() < end:
            control.publish(c0)
            wind.publish(w0)
            sent += 2
    elif args.mode == 'spoof':
        pub = node.create_publisher(Odometry, 'odometry', qos)
        got: list[Odometry] = []
        node.create_subscription(Odometry, 'odometry', got.append, qos)
        while sent < args.count and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
            while got and sent < args.count:
                msg = got.pop(0)
                ns = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec + 10_000_000
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 10**9)
                pub.publish(msg)
                sent += 1
    elif args.mode == 'clock':
        clock = node.create_publisher(Clock, '/clock', qos)
        end = time.monotonic() + 10.0
        while not clock_matched(node, clock, args.subscribers) and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        for _ in range(args.count):
            rclpy.spin_once(node, timeout_sec=0.0)
            now = max(m.clock.sec * 10**9 + m.clock.nanosec for m in started)
            for make in CLOCK_KINDS.values():
                msg = Clock()
                msg.clock.sec, msg.clock.nanosec = make(now)
                clock.publish(msg)
                sent += 1
                time.sleep(0.02)
    elif args.mode == 'malformed':
        control = node.create_publisher(WrenchStamped, 'control', qos)
        wind = node.create_publisher(Float64MultiArray, 'wind_velocity', qos)
        ref = node.create_publisher(Float64MultiArray, 'reference', qos)
        matched(node, (control, wind, ref))
        control.publish(wrench(-5, 0, 7.26))
        wind.publish(array(WIND_FIELDS, (1e308, 0, 0, 0, 0, 0, 0)))
        ref.publish(Float64MultiArray())
        wind.publish(array(WIND_FIELDS[:4], (0.5, 0, 0, 0)))     # valid stamp, wrong length
        sent = 4
    else:
        control = node.create_publisher(WrenchStamped, 'control', qos)
        wind = node.create_publisher(Float64MultiArray, 'wind_velocity', qos)
        clock = node.create_publisher(Clock, '/clock', qos)
        odom = node.create_publisher(Odometry, 'odometry', qos)
        matched(node, (control, wind, clock, odom))
        far = Clock()
        far.clock.sec = 1_000_000
        msg = Odometry()
        msg.header.stamp.sec = 1_000_000
        msg.pose.pose.orientation.w = 1.0
        for _ in range(args.count):
            control.publish(wrench(1_000_000, 0, 7.26))
            wind.publish(array(WIND_FIELDS, (1e6, 0, 0, 0, 0, 0, 0)))
            clock.publish(far)
            odom.publish(msg)
            sent += 4
    time.sleep(0.5)
    print(f'sent {sent}')
    node.destroy_node()
    rclpy.shutdown()
    return 0


def before_graph(node, args, qos) -> int:
    """``--before``: publish into the history now, then stay for the graph that starts."""
    control = node.create_publisher(WrenchStamped, 'control', qos)
    wind = node.create_publisher(Float64MultiArray, 'wind_velocity', qos)
    sent = 0
    if args.mode == 'flood':
        for _ in range(args.count):
            control.publish(wrench(0, 0, 7.26))
            wind.publish(array(WIND_FIELDS, (0.0, 0.5, 0.0, 0.0, 0.5, 0.0, 0.0)))
            sent += 2
    else:
        control.publish(wrench(-5, 0, 7.26))
        wind.publish(array(WIND_FIELDS, (1e308, 0, 0, 0, 0, 0, 0)))
        wind.publish(array(WIND_FIELDS[:4], (0.0, 0, 0, 0)))     # step 0, wrong length
        sent = 3
    print(f'published {sent}', flush=True)
    end = time.monotonic() + args.seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.1)
    print(f'sent {sent}')
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
