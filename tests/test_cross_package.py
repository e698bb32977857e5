"""Checks that need several packages at once (each package's own tests import only it and
what is below it): the controllers against the plant's dynamics, and the parameter
declaration of a real graph node through rclpy."""
from __future__ import annotations

import itertools
import os

import numpy as np
import pytest

from quad_common.graph import node_parameters
from quad_common.measurement import measure
from quad_common.rotations import quaternion_wxyz_from_euler
from quad_control.equations import torques_from_virtual
from quad_sim.plant import Plant, PlantConfig


@pytest.fixture(scope='module')
def params():
    return {'plant': node_parameters('plant', {})}


def test_feedback_linearisation_gives_v_plus_gyro(params):
    # At roll = pitch = 0 (any yaw) the ZYX kinematics give Theta' = eta exactly, so eq 27's
    # Euler rates are the body rates. Euler's equation (SPEC section 2):
    #   I eta' = -eta x (I eta) + Ip (eta x [0, 0, wT]) + tau,
    # so with tau = torques_from_virtual(V, eta) we expect eta' = V + I^-1 Ip (eta x wT e3).
    # (Theta'' itself differs from eta' by W' eta = [q r, -p r, p q] even at zero angles: eq 27
    # is the paper's small-angle model, not exact kinematics, so we test eta'.)
    # Checked twice: against Euler's equation written here, and against the plant's own
    # derivative (rotor aero off, so no wind torque). Tolerance 1e-9 relative to |V| + |gyro|:
    # torques of ~1e-2 N m divided by 4e-3 kg m^2 and rotor speeds recovered through the
    # mixer's sqrt (~1e-16 relative each); any sign or inertia slip is O(1).
    pp = params['plant']
    plant = Plant(PlantConfig.from_params({**pp, 'rotor_aero_enabled': False}))
    v = plant.config.vehicle
    inertia = np.array([v.inertia_xx, v.inertia_yy, v.inertia_zz])
    lam, mu, arm = v.thrust_coefficient, v.torque_coefficient, v.arm_length
    mix = np.array([[lam, lam, lam, lam], [0, -lam * arm, 0, lam * arm],
                    [-lam * arm, 0, lam * arm, 0], [-mu, mu, -mu, mu]])
    rng = np.random.default_rng(9)
    gyro_seen = 0.0
    for _ in range(50):
        yaw = rng.uniform(-3.0, 3.0)
        eta = rng.uniform(-3.0, 3.0, 3)
        vv = rng.uniform(-20.0, 20.0, 3)
        tau = np.array(torques_from_virtual(vv, eta, *inertia))
        s = list(plant.state)
        s[6:10] = quaternion_wxyz_from_euler(0.0, 0.0, yaw)
        s[10:13] = eta
        plant.state = tuple(float(x) for x in s)
        meas = measure(plant.odometry_row())
        np.testing.assert_allclose(meas.euler_rates, eta, rtol=0, atol=1e-14)  # Theta' = eta
        # unbalanced rotor speeds so that wT = -w1 + w2 - w3 + w4 != 0 (yaw torque)
        control = (v.mass * v.gravity, *tau)
        w_sq = np.linalg.solve(mix, np.array(control))
        assert np.all(w_sq > 0.0) and np.all(w_sq < plant.config.max_rotor_speed ** 2)
        w_t = float(np.dot([-1.0, 1.0, -1.0, 1.0], np.sqrt(w_sq)))
        gyro = v.rotor_inertia * np.cross(eta, [0.0, 0.0, w_t]) / inertia
        expected = vv + gyro
        # Euler's equation, written here
        eta_dot = (-np.cross(eta, inertia * eta) + v.rotor_inertia * np.cross(eta, [0, 0, w_t])
                   + tau) / inertia
        scale = np.abs(vv).max() + np.abs(gyro).max()
        np.testing.assert_allclose(eta_dot, expected, rtol=0, atol=1e-9 * scale)
        # the plant's own derivative
        deriv = plant.derivative(control, (0.0, 0.0, 0.0))
        np.testing.assert_allclose(deriv[10:13], expected, rtol=0, atol=1e-9 * scale)
        gyro_seen = max(gyro_seen, np.abs(gyro).max())
    assert gyro_seen > 1e-2   # the gyroscopic term was really exercised (rad/s^2)


#: ROS domains QUAD_TEST_DOMAIN_BASE + 35 .. + 39 (see the root conftest.py)
_BASE = int(os.environ.get('QUAD_TEST_DOMAIN_BASE', '10')) + 35
_DOMAINS = itertools.count()


@pytest.fixture
def ros_context():
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions
    ctx = Context()
    rclpy.init(context=ctx, domain_id=_BASE + next(_DOMAINS) % 5,
               signal_handler_options=SignalHandlerOptions.NO)
    yield ctx
    rclpy.try_shutdown(context=ctx)


@pytest.mark.ros
def test_declare_and_validate_for_the_graph_nodes(ros_context):
    """The shared helper every node uses: conversions, descriptors, cross checks."""
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    from quad_ros.ros_params import InvalidParametersExit, declare_and_validate
    node = Node('position_controller', context=ros_context, parameter_overrides=[
        Parameter('mass', value=1), Parameter('q_z', value=[1, 2, 3]),
        Parameter('horizon_z', value=10.0), Parameter('eso_enabled', value=False)])
    try:
        v = declare_and_validate(node, 'position_controller')
        assert v['mass'] == 1.0 and isinstance(v['mass'], float)
        assert v['q_z'] == (1.0, 2.0, 3.0)
        assert v['horizon_z'] == 10 and isinstance(v['horizon_z'], int)
        assert v['eso_enabled'] is False and v['r_z'] == 0.05
        assert node.get_parameter('q_z').type_ == Parameter.Type.DOUBLE_ARRAY
        assert node.get_parameter('horizon_z').type_ == Parameter.Type.INTEGER
        d = node.describe_parameter('horizon_z')
        assert (d.integer_range[0].from_value, d.integer_range[0].to_value) == (1, 200)
        assert not node.set_parameters([Parameter('mass', value=2.0)])[0].successful
    finally:
        node.destroy_node()
    for over, needle in ((('position_eso_bandwidth', 100.0), 'w0 * time_step <= 0.5'),
                         (('mass', 'heavy'), "'mass' = 'heavy'"),
                         (('q_z', [1.0, 2.0]), 'a list of 3 finite numbers'),
                         (('control_horizon_z', 20), 'horizon_z')):
        bad = Node('position_controller', context=ros_context,
                   parameter_overrides=[Parameter(over[0], value=over[1])])
        try:
            with pytest.raises(InvalidParametersExit) as exc:
                declare_and_validate(bad, 'position_controller')
            assert exc.value.code == 2 and needle in str(exc.value), str(exc.value)
            assert '\n' not in str(exc.value)
        finally:
            bad.destroy_node()
