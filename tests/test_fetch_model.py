"""The Fetch model: published joint limits, masses, collision filtering, named poses."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from pact_drake.fetch import FETCH_MODEL, GRASP_FRAME, load_fetch_spec
from pact_drake.sim.fetch_plant import add_fetch

# name: (lower, upper, velocity, effort), from Fetch's published URDF.
PUBLISHED = {
    "torso_lift_joint": (0.0, 0.38615, 0.1, 450.0),
    "head_pan_joint": (-1.57, 1.57, 1.57, 0.32),
    "head_tilt_joint": (-0.76, 1.45, 1.57, 0.68),
    "shoulder_pan_joint": (-1.6056, 1.6056, 1.256, 33.82),
    "shoulder_lift_joint": (-1.221, 1.518, 1.454, 131.76),
    "upperarm_roll_joint": (-3.1416, 3.1416, 1.571, 76.94),
    "elbow_flex_joint": (-2.251, 2.251, 1.521, 66.18),
    "forearm_roll_joint": (-3.1416, 3.1416, 1.571, 29.35),
    "wrist_flex_joint": (-2.16, 2.16, 2.268, 25.7),
    "wrist_roll_joint": (-3.1416, 3.1416, 2.268, 7.36),
    "l_gripper_finger_joint": (0.0, 0.05, 0.05, 60.0),
    "r_gripper_finger_joint": (0.0, 0.05, 0.05, 60.0),
}
# Joint origins in the parent frame (m).
ORIGINS = {
    "torso_lift_joint": (-0.086875, 0, 0.37743),
    "head_pan_joint": (0.053125, 0, 0.603001),
    "head_tilt_joint": (0.14253, 0, 0.057999),
    "shoulder_pan_joint": (0.119525, 0, 0.34858),
    "shoulder_lift_joint": (0.117, 0, 0.06),
    "upperarm_roll_joint": (0.219, 0, 0),
    "elbow_flex_joint": (0.133, 0, 0),
    "forearm_roll_joint": (0.197, 0, 0),
    "wrist_flex_joint": (0.1245, 0, 0),
    "wrist_roll_joint": (0.1385, 0, 0),
}


@pytest.fixture(scope="module")
def fetch():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.002)
    model = add_fetch(plant)
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    return diagram, plant, scene_graph, model, context


def test_model_instance_and_sizes(fetch):
    _, plant, _, model, _ = fetch
    assert plant.GetModelInstanceName(model) == FETCH_MODEL
    assert plant.num_positions(model) == 15
    assert plant.num_actuated_dofs(model) == 15
    assert plant.HasFrameNamed(GRASP_FRAME, model)


@pytest.mark.parametrize("name", sorted(PUBLISHED))
def test_joint_limits_match_published(fetch, name):
    _, plant, _, model, _ = fetch
    lower, upper, velocity, effort = PUBLISHED[name]
    joint = plant.GetJointByName(name, model)
    assert joint.position_lower_limits()[0] == pytest.approx(lower)
    assert joint.position_upper_limits()[0] == pytest.approx(upper)
    assert joint.velocity_upper_limits()[0] == pytest.approx(velocity)
    assert plant.GetJointActuatorByName(f"{name}_motor", model).effort_limit() == pytest.approx(
        effort
    )


@pytest.mark.parametrize("name", sorted(ORIGINS))
def test_joint_origins_match_published(fetch, name):
    _, plant, _, model, _ = fetch
    joint = plant.GetJointByName(name, model)
    X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
    np.testing.assert_allclose(X_PF.translation(), ORIGINS[name], atol=1e-9)


def test_base_is_planar_and_unlimited(fetch):
    """A day of driving adds whole turns to the yaw: no limit may ever bind."""
    _, plant, _, model, _ = fetch
    assert plant.GetJointByName("base_x", model).type_name() == "prismatic"
    assert plant.GetJointByName("base_y", model).type_name() == "prismatic"
    theta = plant.GetJointByName("base_theta", model)
    assert theta.type_name() == "revolute"
    assert theta.position_upper_limits()[0] == np.inf
    assert theta.position_lower_limits()[0] == -np.inf
    assert load_fetch_spec().upper[2] == np.inf and load_fetch_spec().lower[2] == -np.inf


def test_masses_positive_and_total_like_fetch(fetch):
    _, plant, _, model, context = fetch
    pc = plant.GetMyContextFromRoot(context)
    for index in plant.GetBodyIndices(model):
        body = plant.get_body(index)
        if plant.GetCollisionGeometriesForBody(body):
            assert body.default_mass() > 0, body.name()
    assert 108 < plant.CalcTotalMass(pc, [model]) < 118


def _self_contacts(fetch, q, margin=0.0):
    diagram, plant, scene_graph, model, context = fetch
    pc = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(pc, model, q)
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    inspector = query.inspector()
    return [
        (inspector.GetName(p.id_A), inspector.GetName(p.id_B), p.distance)
        for p in query.ComputeSignedDistancePairwiseClosestPoints(margin)
    ]


@pytest.mark.parametrize("configuration", ["stow", "ready"])
def test_named_configurations_are_collision_free(fetch, configuration):
    q = load_fetch_spec().configuration(configuration)
    assert _self_contacts(fetch, q, margin=0.005) == []


def test_zero_configuration_has_no_self_collision(fetch):
    """Adjacent links overlap at their joints by construction: they must be filtered."""
    assert _self_contacts(fetch, np.zeros(15)) == []


def test_arm_folded_into_the_torso_is_detected(fetch):
    """A check that can fail: the arm swung back into the body is a self collision."""
    spec = load_fetch_spec()
    q = spec.configuration("stow")
    q[spec.index("shoulder_pan_joint")] = 0.0
    q[spec.index("shoulder_lift_joint")] = 1.5
    q[spec.index("elbow_flex_joint")] = 2.2
    q[spec.index("wrist_flex_joint")] = 2.0
    assert _self_contacts(fetch, q) != []


def test_grasp_frame_between_finger_pads_at_full_reach(fetch):
    _, plant, _, model, context = fetch
    pc = plant.GetMyMutableContextFromRoot(context)
    q = np.zeros(15)
    spec = load_fetch_spec()
    q[spec.indices("gripper")] = 0.05
    plant.SetPositions(pc, model, q)
    X_WG = plant.GetFrameByName(GRASP_FRAME, model).CalcPoseInWorld(pc)
    reach = -0.086875 + 0.119525 + 0.117 + 0.219 + 0.133 + 0.197 + 0.1245 + 0.1385 + 0.16645
    np.testing.assert_allclose(X_WG.translation(), [reach, 0, 0.37743 + 0.34858 + 0.06],
                               atol=1e-9)
    left = plant.GetBodyByName("l_gripper_finger_link", model).EvalPoseInWorld(pc)
    right = plant.GetBodyByName("r_gripper_finger_link", model).EvalPoseInWorld(pc)
    assert left.translation()[1] - right.translation()[1] == pytest.approx(0.10)


def test_spec_matches_urdf(fetch):
    _, plant, _, model, _ = fetch
    spec = load_fetch_spec()
    joints = sorted(
        (plant.get_joint(j) for j in plant.GetJointIndices(model)
         if plant.get_joint(j).num_positions() == 1),
        key=lambda j: j.position_start(),
    )
    assert spec.joint_names == tuple(j.name() for j in joints)
    for joint, js in zip(joints, spec.joints, strict=True):
        assert js.lower == pytest.approx(joint.position_lower_limits()[0], abs=1e-4)
        assert js.upper == pytest.approx(joint.position_upper_limits()[0], abs=1e-4)
        assert js.velocity == pytest.approx(joint.velocity_upper_limits()[0], abs=1e-4)
    assert sorted(spec.groups) == ["arm", "base", "gripper", "head", "torso"]
    assert sum(len(v) for v in spec.groups.values()) == 15
    q = spec.configuration("stow", base=(1.0, 2.0, 0.5))
    assert tuple(q[:3]) == (1.0, 2.0, 0.5)
    assert np.all(q >= spec.lower) and np.all(q <= spec.upper)


def test_urdf_parses_without_scene_graph():
    plant = MultibodyPlant(0.0)
    add_fetch(plant)
    plant.Finalize()
    assert plant.num_positions() == 15
