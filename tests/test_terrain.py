"""Ground slopes (per-world gravity tilt) and restitution by name (issue #28).

The slope's physics is checked against a scene whose plane is really tilted (MuJoCo C); the "up" terms of Ant and
Humanoid against hand-built poses on a slope; restitution against a dropped ball's bounce in MuJoCo Warp.
"""

from __future__ import annotations

import dataclasses
import math
import re

import mujoco
import numpy as np
import pytest
import torch

from isaacgym_envs import ASSETS_DIR, compose
from isaacgym_envs.api import build_task
from isaacgym_envs.config import RandomizationConfig, RandomParamConfig, TerrainRandomizationConfig
from isaacgym_envs.randomization import batch_sizes, restitution_table, slope_gravity
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.rotations import quat_from_angle_axis

N = 4
SLOPE_DEG = 15.0


def _with_randomization(task: str, randomization: RandomizationConfig, num_envs: int = N, physics: str = "auto"):
    config = compose([f"task={task}", f"num_envs={num_envs}", f"physics={physics}"])
    task_cfg = dataclasses.replace(config.task, randomize=True, randomization=randomization)
    return dataclasses.replace(config, task=task_cfg)


def _slopes_only(low: float, high: float) -> RandomizationConfig:
    physics = {name: dataclasses.replace(p, enabled=False) for name, p in RandomizationConfig().physics.items()}
    return RandomizationConfig(physics=physics, push=RandomizationConfig().push.__class__(enabled=False),
                               action_noise_std=0.0, action_latency=0,
                               terrain=TerrainRandomizationConfig(slope_deg=[low, high]))


# -- the physics of a slope --------------------------------------------------------------------------------------------
SCENE = """<mujoco><option timestep="0.002"/><worldbody>
<geom type="plane" size="20 20 0.1" friction="0.2" euler="{tilt}"/>
<body name="box" pos="{pos}" euler="{tilt}"><freejoint/>
<geom type="box" size="0.1 0.1 0.1" mass="1" friction="0.2"/></body>
</worldbody></mujoco>"""


def _slide(tilt_deg: float, gravity: np.ndarray, steps: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """The box's position and velocity after `steps`, in the plane's own frame (tilted about +y: x is downhill)."""
    rot = np.zeros(9)
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, np.array([0.0, 1.0, 0.0]), math.radians(tilt_deg))
    mujoco.mju_quat2Mat(rot, quat)
    rot = rot.reshape(3, 3)
    start = rot @ np.array([0.0, 0.0, 0.1])
    model = mujoco.MjModel.from_xml_string(SCENE.format(tilt=f"0 {tilt_deg} 0", pos=" ".join(map(str, start))))
    model.opt.gravity[:] = gravity
    data = mujoco.MjData(model)
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return rot.T @ data.qpos[:3], rot.T @ data.qvel[:3]


def test_tilted_gravity_is_the_physics_of_a_tilted_plane():
    """A box sliding down a really tilted plane (gravity -z) moves exactly as one on the flat plane under the tilted
    gravity that `slope_gravity` gives for the same slope (downhill +x). The two differ only in the box-plane
    collision's rounding in the rotated frame: ~0.1 mm and 0.05% of the speed after 0.8 s and 0.48 m of sliding."""
    slope = torch.tensor([math.radians(20.0)], dtype=torch.float64)
    tilted = slope_gravity(torch.tensor([0.0, 0.0, -9.81], dtype=torch.float64), slope,
                           torch.zeros(1, dtype=torch.float64))[0].numpy()
    reference_pos, reference_vel = _slide(20.0, np.array([0.0, 0.0, -9.81]))
    pos, vel = _slide(0.0, tilted)
    assert reference_pos[0] > 0.3  # it slid downhill (tan 20 deg = 0.36 > friction 0.2)
    np.testing.assert_allclose(pos, reference_pos, atol=3e-4)
    np.testing.assert_allclose(vel[:2], reference_vel[:2], rtol=1e-3, atol=1e-6)  # along the slope (the normal
    # velocity is the soft contact's chatter, ~1 cm/s either way)


@pytest.fixture(scope="module", params=["mujoco", "warp"])
def sloped_ant(request):
    randomization = _slopes_only(SLOPE_DEG, SLOPE_DEG)
    task = build_task(_with_randomization("Ant", randomization, physics=request.param), "cpu", "cpu", seed=0)
    task.reset()
    yield task
    task.close()


def test_each_world_gets_its_own_slope_of_the_drawn_angle(sloped_ant):
    gravity = sloped_ant.sim.model_field("gravity").reshape(-1, 3)
    assert gravity.shape == (N, 3)
    magnitude = torch.linalg.vector_norm(gravity, dim=-1)
    torch.testing.assert_close(magnitude, torch.full((N,), 9.81), rtol=1e-5, atol=1e-5)
    angle = torch.rad2deg(torch.acos(-gravity[:, 2] / magnitude))
    torch.testing.assert_close(angle, torch.full((N,), SLOPE_DEG), rtol=0, atol=1e-3)
    downhill = torch.atan2(gravity[:, 1], gravity[:, 0])
    assert len(set(downhill.round(decimals=3).tolist())) == N  # a direction of its own per world
    assert sloped_ant.randomizer.log_scalars()["randomization/slope_deg_mean"] == pytest.approx(SLOPE_DEG)


def _upright_against(gravity_dir: torch.Tensor) -> torch.Tensor:
    """(N, 4) quaternions turning the body's z axis onto -gravity_dir (N, 3)."""
    up = -gravity_dir
    z = torch.tensor([0.0, 0.0, 1.0]).expand_as(up)
    axis = torch.nn.functional.normalize(torch.cross(z, up, dim=-1), dim=-1)
    angle = torch.acos((z * up).sum(-1).clamp(-1.0, 1.0))
    return quat_from_angle_axis(angle, axis)


def test_ant_up_projection_is_measured_against_gravity_on_a_slope(sloped_ant):
    task = sloped_ant
    slices = task.obs_slices
    task.robot.root_quat_w[:] = _upright_against(task.gravity_dir_w())  # standing plumb on the slope
    assert torch.allclose(task.observation_terms()["up_proj"][:, 0], torch.ones(N), atol=1e-5)
    task.robot.root_quat_w[:] = torch.tensor([1.0, 0.0, 0.0, 0.0])  # lying flat on the slope's surface
    up_proj = task.observation_terms()["up_proj"][:, 0]
    assert torch.allclose(up_proj, torch.full((N,), math.cos(math.radians(SLOPE_DEG))), atol=1e-5)
    assert "up_proj" in slices


def test_humanoid_projected_gravity_on_a_slope():
    task = build_task(_with_randomization("Humanoid", _slopes_only(10.0, 10.0), num_envs=2), "cpu", "cpu", seed=0)
    try:
        task.reset()
        task.robot.root_quat_w[:] = _upright_against(task.gravity_dir_w())
        gravity_b = task.observation_terms()["gravity_b"]
        torch.testing.assert_close(gravity_b, torch.tensor([[0.0, 0.0, -1.0]] * 2), rtol=0, atol=1e-5)
    finally:
        task.close()


def test_gravity_is_batched_only_for_slopes():
    model = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / "ant.xml"))
    flat = _with_randomization("Ant", _slopes_only(0.0, 0.0)).task
    sloped = _with_randomization("Ant", _slopes_only(0.0, 10.0)).task
    assert "gravity" not in batch_sizes(flat, model, N)
    assert batch_sizes(sloped, model, N)["gravity"] == N


@pytest.mark.parametrize("slope, message", [
    ([10.0, 5.0], "slope_deg=[10.0, 5.0] is not allowed"),
    ([0.0, 95.0], "0 <= low <= high < 90"),
    ([5.0], "must be [low, high]"),
])
def test_bad_slopes_are_one_line(slope, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        RandomizationConfig(terrain=TerrainRandomizationConfig(slope_deg=slope))


# -- restitution ------------------------------------------------------------------------------------------------------
BALL = """<mujoco><option timestep="{timestep}"/><worldbody>
<geom type="plane" size="2 2 0.1"/>
<body pos="0 0 {start}"><freejoint/><geom type="sphere" size="0.08" mass="3"/></body>
</worldbody><actuator/></mujoco>"""


def _warp_bounce(restitution: float, timestep: float = 0.002, drop: float = 0.5) -> float:
    """sqrt(apex / drop) of a ball dropped in MuJoCo Warp (Warp's CPU device) with the damping ratio that
    `restitution_table` maps `restitution` to: another ball, mass and height than the table was measured with."""
    import warp as wp

    from isaacgym_envs.randomization import interpolate
    from isaacgym_envs.sim.warp import mjw

    model = mujoco.MjModel.from_xml_string(BALL.format(timestep=timestep, start=drop + 0.08))
    restitutions, ratios = restitution_table(timestep, float(model.geom_solref[0, 0]), tuple(model.geom_solimp[0]))
    ratio = float(interpolate(torch.tensor([restitution]), torch.tensor(restitutions), torch.tensor(ratios))[0])
    model.geom_solref[:, 1] = ratio
    with wp.ScopedDevice("cpu"):
        m = mjw.put_model(model)
        d = mjw.make_data(model, nworld=1, nconmax=8, njmax=32)
        touched, apex = False, 0.0
        for _ in range(int(1.5 / timestep)):
            mjw.step(m, d)
            height, vz = float(d.qpos.numpy()[0, 2]) - 0.08, float(d.qvel.numpy()[0, 2])
            touched |= height < 1e-3
            if touched and vz > 0:
                apex = max(apex, height)
            if touched and apex > 0 and vz < 0:
                break
    return math.sqrt(max(apex, 0.0) / drop)


@pytest.mark.parametrize("restitution", [0.0, 0.3, 0.6])
def test_restitution_gives_the_requested_bounce(restitution):
    assert _warp_bounce(restitution) == pytest.approx(restitution, abs=0.05)


def test_restitution_is_drawn_per_world_into_the_contact_damping_ratio():
    physics = dict(_slopes_only(0.0, 0.0).physics)
    physics["restitution"] = RandomParamConfig(range=[0.05, 0.25], operation="absolute")
    randomization = dataclasses.replace(_slopes_only(0.0, 0.0), physics=physics)
    task = build_task(_with_randomization("Ant", randomization), "cpu", "cpu", seed=0)
    try:
        task.reset()
        ratio = task.sim.model_field("geom_solref")[..., 1]  # (N, ngeom)
        assert ratio.shape[0] == N
        assert len(set(ratio[:, 0].tolist())) == N  # per world
        restitutions, ratios = restitution_table(float(task.mj_model.opt.timestep),
                                                 float(task.mj_model.geom_solref[:, 0].max()),
                                                 tuple(task.mj_model.geom_solimp[0]))
        low = float(np.interp(0.25, restitutions, ratios))
        high = float(np.interp(0.05, restitutions, ratios))
        assert bool(((ratio >= low - 1e-6) & (ratio <= high + 1e-6)).all())
    finally:
        task.close()


def test_bad_restitution_is_one_line():
    with pytest.raises(ConfigError, match="restitution is the coefficient itself"):
        RandomizationConfig(physics={"restitution": RandomParamConfig(range=[0.2, 0.5])})
    with pytest.raises(ConfigError, match="restitution is the coefficient itself"):
        RandomizationConfig(physics={"restitution": RandomParamConfig(range=[0.2, 1.5], operation="absolute")})


def test_worlds_fall_along_their_own_tilted_gravity(sloped_ant):
    """On each engine the physics reads each world's gravity: after one control step from rest, the torso's
    horizontal velocity points downhill, toward that world's own direction."""
    task = sloped_ant
    task.reset_envs(torch.arange(N))
    task.robot.root_pos_w[:, 2] += 1.0  # in the air: no contact forces yet
    task.robot.root_lin_vel_w[:] = 0.0
    task.step(torch.zeros(N, task.num_actions))
    velocity = task.robot.root_lin_vel_w[:, :2]
    gravity = task.gravity_dir_w()[:, :2]
    cosine = (velocity * gravity).sum(-1) / (torch.linalg.vector_norm(velocity, dim=-1)
                                             * torch.linalg.vector_norm(gravity, dim=-1))
    assert bool((cosine > 0.99).all()), cosine
