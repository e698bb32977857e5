"""Seeing the vehicle: the visualizer in an in-process graph, and what a recorded bag shows.

The five lockstep nodes, the recorder and the visualizer fly 2 s of the paper scenario on one
executor; a probe subscribes as RViz does (default QoS).  The bag is then decoded with the
``mcap`` + ``mcap_ros2`` libraries (which share no code with the writer): /tf holds one
world -> base_link transform per step at the recorded ground truth, the paths and markers one
message per 10 steps, in frame world, with the expected counts and poses.

Poses are float64 copied from the ground truth (no arithmetic), so they are compared exactly;
marker positions involve a rotation, compared to 1e-12 m (a few float64 roundings of O(1)
numbers).  Runs must also keep the lockstep's results: the visualizer is a sink and the test
checks that the ground truth it drew is the no-ROS loop's.
"""
from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from quad_bringup import inprocess, loop, scenario
from quad_common import graph, topics
from quad_ros.node_main import spin_until

DURATION = 2.0
DT = 0.01
LAST = int(round(DURATION / DT))
FRAMES = LAST // 10 + 1              # steps 0, 10, ..., 200


def _decode_bag(path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    out: dict[str, list] = {}
    with open(path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        channels = {c.topic: c for c in reader.get_summary().channels.values()}
        for _schema, channel, message, decoded in reader.iter_decoded_messages():
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out, channels


#: How far a bag time (the recorder's receive time on the simulated clock) may be from the
#: message's own stamp: the plant runs at most MAX_LEAD = 200 steps (2 s) ahead of the
#: recorder, and a message may arrive just before the /clock of its step.
RECEIVE_SLACK_NS = 2_000_000_000


def _assert_receive_times(messages, stamp_of=lambda m: m.header.stamp) -> None:
    """Bag times in order, each within RECEIVE_SLACK_NS of the message's header stamp."""
    times = [t for t, _ in messages]
    assert times == sorted(times), times[:10]
    for t, m in messages:
        st = stamp_of(m)
        assert abs(t - (st.sec * 10**9 + st.nanosec)) <= RECEIVE_SLACK_NS, (t, st)


@pytest.mark.ros
def test_visualizer_in_the_graph_and_the_bag_shows_the_vehicle(tmp_path, domain_id):
    import rclpy
    from nav_msgs.msg import Path
    from rclpy.context import Context
    from rclpy.parameter import Parameter
    from visualization_msgs.msg import MarkerArray

    from quad_recording.recorder_node import RecorderNode
    from quad_ros.node_main import make_executor
    from quad_viz import geometry as geo
    from quad_viz.visualizer_node import VisualizerNode

    params = scenario.load([scenario.scenario_path('paper')], {'duration': DURATION})
    params_file = tmp_path / 'parameters.yaml'
    scenario.to_params_file(params, params_file, topics.NAMESPACE)
    # the visualizer gets the run's values of the parameters it declares (vehicle, lockstep)
    flat = scenario.flat(params)
    declared = {p.name for p in graph.parameter_specs(graph.VISUALIZER.name)}
    viz_params = [Parameter(k, value=v) for k, v in flat.items() if k in declared]
    assert {'time_step', 'duration', 'arm_length', 'mass'} <= {p.name for p in viz_params}

    bag = tmp_path / 'bag'
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    nodes = []
    got: dict[str, list] = {'path': [], 'markers': []}
    try:
        nodes = inprocess.build_nodes(str(params_file), ctx)
        viz = VisualizerNode(context=ctx, parameter_overrides=viz_params)
        rec = RecorderNode(context=ctx, namespace=topics.NAMESPACE, parameter_overrides=[
            Parameter('bag_path', value=str(bag)),
            Parameter('metadata_json', value=json.dumps(flat)),
            Parameter('stop_after', value=LAST * DT)])
        probe = rclpy.create_node('rviz_like', namespace=topics.NAMESPACE, context=ctx)
        probe.create_subscription(Path, 'viz/path', got['path'].append, 10)
        probe.create_subscription(MarkerArray, 'viz/markers', got['markers'].append, 10)
        nodes += [viz, rec, probe]
        ex = make_executor(context=ctx)
        for n in nodes:
            ex.add_node(n)
        done = lambda: (rec.finished and viz.published == FRAMES  # noqa: E731
                        and rec.counts.get('/quad/viz/markers') == FRAMES
                        and rec.counts.get('/quad/viz/reference_path') == FRAMES
                        and len(got['markers']) > 0)
        assert spin_until(ex, done, 120.0), (viz.published, rec.counts)
        assert viz.last_frame == LAST and viz.frames.dropped == 0
        assert all(not s.skipped for s in viz.sequences.values())
    finally:
        for n in nodes:
            close = getattr(n, 'close', None)
            if close is not None:
                close()
        for n in nodes:
            n.destroy_node()
        rclpy.shutdown(context=ctx)

    # live, as RViz sees it: Paths and markers in world
    assert got['path'] and all(p.header.frame_id == 'world' for p in got['path'])
    assert all(len(m.markers) == 10 and m.markers[0].header.frame_id == 'world'
               for m in got['markers'])

    msgs, channels = _decode_bag(bag / 'bag.mcap')
    truth = msgs['/quad/ground_truth/odometry']
    reference = msgs['/quad/reference']
    assert len(truth) == LAST + 1

    # /tf: one per step, world -> base_link at the recorded ground truth
    tf = msgs['/tf']
    assert len(tf) == LAST + 1
    for (t_ns, m), (gt_ns, odom) in zip(tf, truth):
        assert len(m.transforms) == 1
        tr = m.transforms[0]
        assert t_ns == gt_ns
        assert tr.header.frame_id == 'world' and tr.child_frame_id == 'base_link'
        assert (tr.header.stamp.sec, tr.header.stamp.nanosec) == (odom.header.stamp.sec,
                                                                 odom.header.stamp.nanosec)
    k = 150
    tr = tf[k][1].transforms[0].transform
    pose = truth[k][1].pose.pose
    assert (tr.translation.x, tr.translation.y, tr.translation.z) == (
        pose.position.x, pose.position.y, pose.position.z)
    assert (tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w) == (
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w)
    # ... and that ground truth is the no-ROS loop's (the sinks did not disturb the lockstep)
    expected = loop.run(params)
    assert np.array_equal(expected.data['ground_truth'][k][:3],
                          [tr.translation.x, tr.translation.y, tr.translation.z])

    # the paths: one message per 10 steps, growing by one pose, ending at the vehicle
    for name, source in (('/quad/viz/path', truth), ('/quad/viz/reference_path', reference)):
        paths = msgs[name]
        assert [p.header.stamp.sec * 10**9 + p.header.stamp.nanosec for _, p in paths] == \
            [10 * j * 10_000_000 for j in range(FRAMES)]
        _assert_receive_times(paths)
        assert [len(p.poses) for _, p in paths] == list(range(1, FRAMES + 1))
        last = paths[-1][1]
        assert last.header.frame_id == 'world'
        assert all(p.header.frame_id == 'world' for p in last.poses)
        for j, pose in enumerate(last.poses):
            src = source[10 * j][1]
            want = ((src.pose.pose.position.x, src.pose.pose.position.y,
                     src.pose.pose.position.z) if name.endswith('/path')
                    else tuple(src.data[1:4]))
            got_xyz = (pose.pose.position.x, pose.pose.position.y, pose.pose.position.z)
            assert got_xyz == want, (name, j)

    # the markers: body, four arms, four rotors, wind; rotors where SPEC section 2 puts them
    markers = msgs['/quad/viz/markers']
    assert len(markers) == FRAMES
    t_last, last = markers[-1]
    stamp = last.markers[0].header.stamp
    assert stamp.sec * 10**9 + stamp.nanosec == LAST * 10_000_000
    _assert_receive_times(markers, lambda m: m.markers[0].header.stamp)
    assert sorted((m.ns, m.id) for m in last.markers) == sorted(
        [('body', 0), ('wind', 0)] + [(ns, i) for ns in ('arms', 'rotors') for i in range(1, 5)])
    odom = truth[LAST][1].pose.pose
    position = (odom.position.x, odom.position.y, odom.position.z)
    q = (odom.orientation.x, odom.orientation.y, odom.orientation.z, odom.orientation.w)
    arm = flat['arm_length']
    rotors = {m.id: m for m in last.markers if m.ns == 'rotors'}
    for i, hub in enumerate(geo.rotor_positions(position, q, arm, lift=0.1 * arm), start=1):
        p = rotors[i].pose.position
        assert max(abs(a - b) for a, b in zip((p.x, p.y, p.z), hub)) < 1e-12, i
        assert rotors[i].header.frame_id == 'world'

    # bags like rosbag2's: offered QoS per topic, ros_distro jazzy
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['ros_distro'] == 'jazzy'
    offered = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
               for t in info['topics_with_message_count']}
    assert offered['/quad/odometry'][0]['durability'] == 'transient_local'
    assert offered['/quad/viz/markers'][0]['reliability'] == 'reliable'
    assert yaml.safe_load(channels['/clock'].metadata['offered_qos_profiles']) == \
        offered['/clock']


def test_foxglove_layout_and_rviz_config_show_the_graph_topics():
    """docs/foxglove_layout.json and docs/quad.rviz name the visualizer's topics, the world
    frame, and (Foxglove's plots) the layout fields they say they plot."""
    from pathlib import Path

    from quad_common import layouts
    docs = Path(__file__).resolve().parents[1] / 'docs'
    layout = json.loads((docs / 'foxglove_layout.json').read_text())
    panels = layout['configById']
    three_d = panels['3D!vehicle']
    assert three_d['followTf'] == 'world'
    assert set(three_d['topics']) == {topics.resolved(t) for t in topics.VIZ}
    assert all(v['visible'] for v in three_d['topics'].values())
    by_name = {topics.resolved(t): t for t in topics.ALL}
    for axis in 'xyz':
        flown, ref = (p['value'] for p in panels[f'Plot!{axis}']['paths'])
        assert flown == f'{topics.resolved(topics.GROUND_TRUTH)}.pose.pose.position.{axis}'
        assert ref == f'{topics.resolved(topics.REFERENCE)}.data[{layouts.REFERENCE.index(axis)}]'
    for panel in panels.values():
        for p in panel.get('paths', ()):
            topic = by_name[p['value'].split('.')[0]]          # a topic of the graph
            if '.data[' in p['value']:
                index = int(p['value'].split('.data[')[1].rstrip(']'))
                assert 1 <= index < topic.layout.size, p['value']   # 0 is t
                assert topic.layout.fields[index] in p['label'].split(), p  # says what it is
    # every panel of the layout tree exists
    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node['first']) + leaves(node['second'])
    assert sorted(leaves(layout['layout'])) == sorted(panels)

    rviz = yaml.safe_load((docs / 'quad.rviz').read_text())['Visualization Manager']
    assert rviz['Global Options']['Fixed Frame'] == 'world'
    displays = rviz['Displays']
    kinds = [d['Class'] for d in displays]
    assert 'rviz_default_plugins/TF' in kinds
    paths = [d['Topic']['Value'] for d in displays if d['Class'] == 'rviz_default_plugins/Path']
    assert sorted(paths) == sorted(topics.resolved(t) for t in (topics.VIZ_PATH,
                                                                 topics.VIZ_REFERENCE_PATH))
    (markers,) = [d for d in displays if d['Class'] == 'rviz_default_plugins/MarkerArray']
    assert markers['Topic']['Value'] == topics.resolved(topics.VIZ_MARKERS)
    assert set(markers['Namespaces']) == {'body', 'arms', 'rotors', 'wind'}
