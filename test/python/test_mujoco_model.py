"""The MuJoCo scene's physics against independent expectations: the stiffness the pads
present (the paper's k, whatever the object's mass), the static friction of a resting object
(mu m g), an object tipping when pushed above its centre of mass (and sliding when pushed
low), the object's placement, and determinism."""

import math

import mujoco
import numpy as np
import pytest
from tactile_grasp_controller.simulation.mujoco_model import SceneSpec, build_model

G = 9.81


def run(spec, seconds, control=None, force=None):
    """Steps the scene; `control(d)` sets the finger efforts, `force(d)` the applied forces."""
    m = build_model(spec)
    d = mujoco.MjData(m)
    for joint in ("gripper_left_finger_joint", "gripper_right_finger_joint"):
        d.qpos[m.joint(joint).qposadr[0]] = 0.04  # open
    mujoco.mj_forward(m, d)
    for _ in range(round(seconds / spec.timestep)):
        d.qfrc_applied[:] = 0.0
        if control:
            control(m, d)
        if force:
            force(m, d)
        mujoco.mj_step(m, d)
    return m, d


def object_pose(m, d):
    """The object's position (x, y, z) and orientation quaternion (w, x, y, z)."""
    a = m.joint("object").qposadr[0]
    return d.qpos[a : a + 3], d.qpos[a + 3 : a + 7]


def squeeze(effort):
    def control(_m, d):
        d.ctrl[:] = [-effort, -effort]  # negative along each finger's opening axis: closing

    return control


def push(body, force, height):
    """A horizontal push along +y at `height` above the table, through the body's x, y."""

    def apply(m, d):
        b = m.body(body).id
        point = np.array([d.xpos[b][0], d.xpos[b][1], height])
        mujoco.mj_applyFT(m, d, np.array([0.0, force, 0.0]), np.zeros(3), point, b, d.qfrc_applied)

    return apply


@pytest.mark.parametrize("k", [800.0, 1000.0, 2500.0])  # Table II: styrofoam, tape, bottle
@pytest.mark.parametrize("mass", [0.002, 0.265])
def test_each_pad_presents_the_papers_stiffness_whatever_the_mass(k, mass):
    spec = SceneSpec(shape="box", size=(0.02, 0.02, 0.025), mass=mass, pad_stiffness=k)
    effort = 2.0
    m, d = run(spec, 2.0, control=squeeze(effort))
    for name in ("left", "right"):
        deflection = d.qpos[m.joint(f"{name}_load_cell").qposadr[0]]
        assert deflection == pytest.approx(effort / k, rel=0.01)
        normal = 0.0
        for i in range(d.ncon):
            if m.geom(d.contact[i].geom1).name == f"{name}_pad" or (
                m.geom(d.contact[i].geom2).name == f"{name}_pad"
            ):
                f = np.zeros(6)
                mujoco.mj_contactForce(m, d, i, f)
                normal += f[0]
        assert normal == pytest.approx(effort, rel=0.01)  # the load cell's k x deflection


@pytest.mark.parametrize("mu", [0.3, 0.6])
def test_a_resting_object_slips_at_mu_m_g(mu):
    spec = SceneSpec(shape="box", size=(0.02, 0.02, 0.01), mass=0.1, table_friction=mu)
    limit = mu * 0.1 * G
    height = 0.005  # below the centre: it slides, it does not tip
    m, held = run(spec, 0.5, force=push("object", 0.9 * limit, height))
    assert abs(object_pose(m, held)[0][1]) < 1e-4  # stuck below mu m g
    m, slid = run(spec, 0.5, force=push("object", 1.1 * limit, height))
    assert object_pose(m, slid)[0][1] > 0.005  # above, it slides


def tilt(m, d):
    """The object's tilt from upright, rad."""
    _, x, y, _ = object_pose(m, d)[1]
    up = 1 - 2 * (x * x + y * y)  # z-component of the object's z axis
    return math.acos(max(-1.0, min(1.0, up)))


def test_a_tall_object_tips_when_pushed_above_its_centre_and_slides_when_pushed_low():
    spec = SceneSpec(shape="box", size=(0.01, 0.01, 0.05), mass=0.1, table_friction=0.8)
    weight = 0.1 * G
    # High: the push's moment about the far edge (F h) beats the weight's (m g w) long before
    # friction (0.8 m g) gives way: F = 0.3 m g at h = 0.09 m, against m g w / h = 0.11 m g.
    m, high = run(spec, 0.15, force=push("object", 0.3 * weight, 0.09))
    angle = tilt(m, high)
    assert angle > math.radians(20)
    # Turning about its far bottom edge (y = +0.01), not sliding: the centre is where that
    # rotation puts it.
    pivoted = 0.01 - (0.01 * math.cos(angle) - 0.05 * math.sin(angle))
    assert object_pose(m, high)[0][1] == pytest.approx(pivoted, abs=5e-4)
    # Low: 1.0 m g at 5 mm exceeds friction (0.8 m g) but would tip it only above 2 m g: it
    # slides and stays up (rocking a few degrees on its base as friction pulls its foot).
    m, low = run(spec, 0.3, force=push("object", 1.0 * weight, 0.005))
    assert tilt(m, low) < math.radians(15) and object_pose(m, low)[0][1] > 0.005


def test_the_object_is_placed_with_its_offsets_and_yaw():
    spec = SceneSpec(
        shape="box", size=(0.02, 0.03, 0.025), offset_along=0.012, offset_across=-0.004, yaw=0.3
    )
    m = build_model(spec)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    b = m.body("object").id
    assert d.xpos[b] == pytest.approx([-0.004, 0.012, 0.025])
    yaw = math.atan2(d.xmat[b][3], d.xmat[b][0])
    assert yaw == pytest.approx(0.3)


def test_the_simulation_is_deterministic():
    spec = SceneSpec(shape="cylinder", size=(0.0255, 0.05), offset_along=0.012)
    _, a = run(spec, 1.0, control=squeeze(3.0))
    _, b = run(spec, 1.0, control=squeeze(3.0))
    assert np.array_equal(a.qpos, b.qpos) and np.array_equal(a.qvel, b.qvel)


@pytest.mark.parametrize(
    "field",
    [
        dict(shape="cone"),
        dict(shape="box", size=(0.01, 0.01)),
        dict(mass=0.0),
        dict(pad_stiffness=-1.0),
        dict(table_friction=-0.1),
    ],
)
def test_a_bad_scene_is_refused(field):
    with pytest.raises(ValueError):
        build_model(SceneSpec(**field))
