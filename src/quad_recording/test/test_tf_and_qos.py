"""Bags like rosbag2 Jazzy's: each topic's offered QoS profiles in metadata.yaml, in the MCAP
channel metadata (and sqlite3's topics table), ``ros_distro: jazzy``; and /tf in the bag, one
transform per ground-truth message, at the true pose.

The expected profiles are written out by hand in rosbag2 Jazzy's version-9 form
(rosbag2_storage qos.cpp: policies by name, durations as {sec, nsec}, rmw's infinite duration
9223372036 s 854775807 ns for an unset one); the lockstep profile itself is read from
``quad_ros.qos`` as the recorder does.
"""
from __future__ import annotations

import sqlite3

import pytest
import yaml

from quad_common import topics
from quad_recording.bag_writer import BagError, BagWriter, qos_description
from quad_recording.tf_frames import tf_bytes, tf_message_bytes

INF = {'sec': 9223372036, 'nsec': 854775807}


def _profile(depth, reliability='reliable', durability='volatile', deadline=INF):
    return {'history': 'keep_last', 'depth': depth, 'reliability': reliability,
            'durability': durability, 'deadline': deadline, 'lifespan': INF,
            'liveliness': 'automatic', 'liveliness_lease_duration': INF,
            'avoid_ros_namespace_conventions': False}


def _write(path, storage):
    from quad_ros.qos import LOCKSTEP_DEPTH, publisher_qos
    lockstep = _profile(LOCKSTEP_DEPTH, durability='transient_local')
    custom = _profile(5, reliability='best_effort', deadline={'sec': 1, 'nsec': 5})
    expected = {'/quad/odometry': [lockstep], '/clock': [custom, lockstep], '/bare': []}
    with BagWriter(path, storage) as w:
        w.add_topic('/quad/odometry', 'nav_msgs/msg/Odometry', qos=publisher_qos())
        w.add_topic('/clock', 'rosgraph_msgs/msg/Clock',
                    qos=[{'reliability': 'best_effort', 'depth': 5,
                          'deadline': {'sec': 1, 'nsec': 5}}, publisher_qos()])
        w.add_topic('/bare', 'std_msgs/msg/Empty')
        w.set_custom_data('note', 'ros_distro: rosbags')   # only the real key changes
    return expected


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_offered_qos_and_ros_distro_as_rosbag2_jazzy_writes_them(tmp_path, storage):
    path = tmp_path / 'bag'
    expected = _write(path, storage)
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['ros_distro'] == 'jazzy'
    assert info['custom_data'] == {'note': 'ros_distro: rosbags'}
    found = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
             for t in info['topics_with_message_count']}
    assert found == expected   # a YAML list of profiles (version 9), not a string

    if storage == 'mcap':
        from mcap.reader import make_reader
        with open(path / 'bag.mcap', 'rb') as f:
            reader = make_reader(f)
            channels = {c.topic: c.metadata for c in reader.get_summary().channels.values()}
            inside = [m for m in reader.iter_metadata() if m.name == 'rosbag2']
        # MCAP channel metadata: the same list, serialized as a YAML string
        assert {t: yaml.safe_load(m['offered_qos_profiles']) for t, m in channels.items()} \
            == expected
        assert len(inside) == 1
        serialized = yaml.safe_load(inside[0].metadata['serialized_metadata'])
    else:
        con = sqlite3.connect(path / 'bag.db3')
        try:
            rows = con.execute('SELECT name, offered_qos_profiles FROM topics').fetchall()
            serialized = yaml.safe_load(con.execute('SELECT metadata FROM metadata')
                                        .fetchone()[0])
        finally:
            con.close()
        assert {n: yaml.safe_load(q) for n, q in rows} == expected
    assert serialized['ros_distro'] == 'jazzy'
    assert {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
            for t in serialized['topics_with_message_count']} == expected


def test_rosbags_reads_the_profiles_back(tmp_path):
    from rosbags.interfaces import QosDurability, QosReliability
    from rosbags.rosbag2 import Reader
    path = tmp_path / 'bag'
    _write(path, 'mcap')
    with Reader(path) as reader:
        conns = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
        assert reader.ros_distro == 'jazzy'
    (odom,) = conns['/quad/odometry']
    assert odom.reliability == QosReliability.RELIABLE
    assert odom.durability == QosDurability.TRANSIENT_LOCAL
    assert [q.reliability for q in conns['/clock']] == [QosReliability.BEST_EFFORT,
                                                        QosReliability.RELIABLE]


def test_qos_description_of_rclpy_profiles_and_bad_descriptions():
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy
    p = QoSProfile(depth=7, reliability=ReliabilityPolicy.BEST_EFFORT,
                   deadline=Duration(seconds=1, nanoseconds=500_000_000),
                   liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
                   liveliness_lease_duration=Duration(seconds=3))
    d = qos_description(p)
    assert d == {**_profile(7, reliability='best_effort',
                            deadline={'sec': 1, 'nsec': 500_000_000}),
                 'liveliness': 'manual_by_topic',
                 'liveliness_lease_duration': {'sec': 3, 'nsec': 0}}
    # SYSTEM_DEFAULT policies are written as rmw resolves them
    d = qos_description(QoSProfile(depth=1, durability=DurabilityPolicy.SYSTEM_DEFAULT))
    assert d['durability'] == 'volatile' and d['reliability'] == 'reliable'
    for bad, match in (({'reliability': 'sometimes'}, 'reliability'),
                       ({'depth': -1}, 'depth'), ({'colour': 'red'}, 'unknown QoS keys'),
                       ({'deadline': {'sec': 1}}, 'deadline'),
                       ({'lifespan': -5}, 'negative')):
        with pytest.raises(BagError, match=match) as exc:
            qos_description(bad)
        assert '\n' not in str(exc.value)


@pytest.mark.ros
def test_the_description_matches_what_discovery_reports_for_a_lockstep_publisher(domain_id):
    """rosbag2's recorder learns the offer from discovery: the policies that matter for
    ``ros2 bag play`` (all but history and depth, which discovery does not carry) agree."""
    import time

    import rclpy
    from rclpy.context import Context
    from std_msgs.msg import Empty

    from quad_ros.qos import publisher_qos
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    try:
        node = rclpy.create_node('offer', context=ctx)
        node.create_publisher(Empty, '/offered', publisher_qos())
        deadline = time.monotonic() + 10.0
        infos = []
        while not infos and time.monotonic() < deadline:
            infos = node.get_publishers_info_by_topic('/offered')
            time.sleep(0.05)
        assert infos, 'own publisher not discovered'
        discovered = qos_description(infos[0].qos_profile)
        ours = qos_description(publisher_qos())
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
    for key in ('reliability', 'durability', 'deadline', 'lifespan', 'liveliness',
                'liveliness_lease_duration', 'avoid_ros_namespace_conventions'):
        assert discovered[key] == ours[key], key


def test_tf_bytes_are_a_tf_message_of_the_ground_truth_pose():
    from rosbags.typesys import Stores, get_typestore
    row = (0.5, -1.25, 3.0, 0.1, -0.2, 0.3, 0.927361849549570) + (0.0,) * 6
    data = tf_message_bytes(row, 12_340_000_000)
    ts = get_typestore(Stores.ROS2_JAZZY)
    msg = ts.deserialize_cdr(data, topics.TF_TYPE)
    (tr,) = msg.transforms
    assert (tr.header.stamp.sec, tr.header.stamp.nanosec) == (12, 340_000_000)
    assert tr.header.frame_id == 'world' and tr.child_frame_id == 'base_link'
    t, q = tr.transform.translation, tr.transform.rotation
    assert (t.x, t.y, t.z, q.x, q.y, q.z, q.w) == row[:7]   # float64 copied: exact


def test_direct_tf_encoding_equals_the_rosbags_serializer():
    """The recorder's direct encoder gives the type store's bytes exactly, for random poses and
    stamps (either one wrong in a field offset, alignment or string would differ)."""
    import random
    rng = random.Random(7)
    for _ in range(200):
        row = tuple(rng.uniform(-1e3, 1e3) for _ in range(7)) + (0.0,) * 6
        stamp_ns = rng.randrange(0, 2 ** 31) * 1_000_000_000 + rng.randrange(0, 10 ** 9)
        assert tf_bytes(row, stamp_ns) == tf_message_bytes(row, stamp_ns)


@pytest.mark.ros
def test_recorder_writes_one_tf_per_ground_truth_step_and_the_visualizer_topics(tmp_path,
                                                                               domain_id):
    """The recorder (every topic) fed 50 ground-truth steps and a stale repeat, plus a stand-in
    visualizer: /tf holds one transform per step at the recorded pose, the visualizer's topics
    enter the bag with their offered QoS.  No /clock is published here, so every message is
    logged at simulated time 0 (receive time on the simulated clock), and the transforms keep
    the ground truth's header stamps."""

    import rclpy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry, Path
    from rclpy.context import Context
    from rclpy.parameter import Parameter
    from rclpy.serialization import deserialize_message
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    from visualization_msgs.msg import Marker, MarkerArray

    from quad_recording.recorder_node import RecorderNode
    from quad_recording.testing import make_messages, step_values
    from quad_ros.node_main import make_executor, spin_until
    from quad_ros.qos import VISUALIZATION_DEPTH, publisher_qos, visualization_qos

    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    bag = tmp_path / 'bag'
    nodes = []
    try:
        rec = RecorderNode(context=ctx, namespace='quad',
                           parameter_overrides=[Parameter('bag_path', value=str(bag))])
        pub = rclpy.create_node('feeder', namespace='quad', context=ctx)
        nodes = [rec, pub]
        gt = pub.create_publisher(Odometry, topics.GROUND_TRUTH.name, publisher_qos())
        path_pub = pub.create_publisher(Path, 'viz/path', visualization_qos())
        marker_pub = pub.create_publisher(MarkerArray, 'viz/markers', visualization_qos())
        ex = make_executor(context=ctx)
        for n in nodes:
            ex.add_node(n)

        assert spin_until(ex, lambda: gt.get_subscription_count() and
                          path_pub.get_subscription_count() and
                          marker_pub.get_subscription_count(), 15.0), 'discovery'
        assert '/quad/viz/path' not in rec.counts      # enters the bag with its first message
        for k in range(50):
            gt.publish(make_messages(k)['ground_truth'])
        gt.publish(make_messages(10)['ground_truth'])  # a stale repeat: no second transform
        path = Path()
        path.header.frame_id = 'world'
        path.header.stamp.nanosec = 100_000_000
        path.poses = [PoseStamped()]
        marker = Marker()
        marker.header.stamp.nanosec = 200_000_000
        path_pub.publish(path)
        marker_pub.publish(MarkerArray(markers=[marker]))
        assert spin_until(ex, lambda: rec.counts.get('/quad/ground_truth/odometry') == 51
                          and rec.counts.get('/quad/viz/markers') == 1, 15.0), rec.counts
        assert rec.frames.tf.written == 50 and rec.frames.tf.skipped == {'not_after_last': 1}
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.shutdown(context=ctx)

    with AnyReader([bag]) as reader:
        got = {}
        for conn, t_ns, raw in reader.messages():
            got.setdefault(conn.topic, []).append((t_ns, conn.msgtype, raw))
    tfs = got['/tf']
    assert [t for t, _, _ in tfs] == [0] * 50
    ts = get_typestore(Stores.ROS2_JAZZY)
    for k, (t_ns, msgtype, raw) in enumerate(tfs):
        (tr,) = ts.deserialize_cdr(raw, msgtype).transforms
        v, q = tr.transform.translation, tr.transform.rotation
        assert (v.x, v.y, v.z, q.x, q.y, q.z, q.w) == step_values(k)['ground_truth'][:7]
        assert tr.header.stamp.sec * 10**9 + tr.header.stamp.nanosec == k * 10_000_000
    assert [t for t, _, _ in got['/quad/viz/path']] == [0]
    assert [t for t, _, _ in got['/quad/viz/markers']] == [0]
    assert deserialize_message(got['/quad/viz/path'][0][2], Path).header.frame_id == 'world'
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    offered = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
               for t in info['topics_with_message_count']}
    assert offered['/quad/viz/path'] == [_profile(VISUALIZATION_DEPTH,
                                                  durability='transient_local')]
    assert offered['/tf'] == [_profile(100)]       # tf2_ros's broadcaster: depth 100, volatile
    assert '/quad/viz/reference_path' not in offered  # never published: not in the bag
