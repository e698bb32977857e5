"""QoS profiles of the graph, defined once.

* Publishers of the lockstep topics: reliable, transient local, KEEP_LAST ``LOCKSTEP_DEPTH``.
  The history lets a reliable reader that falls behind catch up: the plant never runs more
  than ``MAX_LEAD`` steps ahead of the recorder (it waits for its acknowledgements), far
  inside the depth, so nothing a slow subscriber has not read is ever dropped.
* Subscriptions of the lockstep topics (every node and sink): reliable, volatile, KEEP_ALL.
  Volatile, so that a publisher with ROS 2's default QoS (reliable, volatile, depth 10, as
  ros2/examples writes nodes) is compatible and can replace any node; KEEP_ALL, so that a
  flood of foreign messages on a topic cannot push the run's own messages out of the
  reader's history before the node sees them (with KEEP_LAST 1000, 3 s of flooding lost
  half of a genuine 100 Hz stream here; with KEEP_ALL, none).  Volatile readers get no
  history, so step 0 waits until the graph is matched (``lockstep``'s start-up gate).
* Announcements (who is ready, how far the recorder got): reliable, transient local, depth
  1, so a late joiner gets each writer's latest.
"""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: Depth of every lockstep publisher's history.
LOCKSTEP_DEPTH = 1000
#: Most steps the plant runs ahead of the recorder's acknowledged step (a fifth of the depth).
MAX_LEAD = 200
#: The recorder acknowledges its progress every this many steps (and at the end).
ACK_EVERY = 10


def publisher_qos() -> QoSProfile:
    """Reliable, transient local, deep: what every lockstep output offers."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def subscription_qos() -> QoSProfile:
    """Reliable, volatile, KEEP_ALL: what every lockstep input (and sink) requests."""
    return QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=LOCKSTEP_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def free_subscription_qos() -> QoSProfile:
    """What a free-running node's inputs request: best effort, volatile, the newest few
    (``sync: free`` uses the newest message of each topic).  A best-effort subscription
    matches reliable and best-effort publishers alike (sensor-data QoS, as most estimators
    and drivers publish)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                      reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


def join_probe_qos() -> QoSProfile:
    """A lockstep node's look at the plant's /clock history at start-up: reliable,
    transient local, the newest only (a node that joins late sees the step the run is at)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def announcement_qos() -> QoSProfile:
    """Reliable, transient local, depth 1: what an announcer offers (its latest announcement,
    also to a subscriber that matches later)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


#: Queue of an announcement subscriber: one topic has many writers (every node announces on
#: ``graph_ready``), and a KEEP_LAST queue is per topic, not per writer.
ANNOUNCEMENT_QUEUE = 64


def announcement_subscription_qos() -> QoSProfile:
    """What a listener to announcements requests: ``announcement_qos`` with a queue deep
    enough for every writer's announcement (depth 1 would keep only the newest of several
    that arrive between two executor turns, and lose a node's 'ready' for good)."""
    qos = announcement_qos()
    qos.depth = ANNOUNCEMENT_QUEUE
    return qos


# --- issue 12: visualisation (quad_viz) and /tf ------------------------------------------------
#: Depth of the visualizer's publishers: a recorder or RViz that matches late still gets the
#: last VISUALIZATION_DEPTH messages (10 s of simulated time at the default rate), while a
#: late viewer is not flooded with a whole run of paths.
VISUALIZATION_DEPTH = 100


def visualization_qos() -> QoSProfile:
    """Reliable, transient-local, depth ``VISUALIZATION_DEPTH``: what the visualizer offers on
    its paths and markers (a default RViz or Foxglove subscription, volatile, matches it)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=VISUALIZATION_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def tf_qos() -> QoSProfile:
    """Reliable, volatile, depth 100: what tf2_ros's TransformBroadcaster offers on /tf."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)
