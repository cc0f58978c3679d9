"""AnymalTerrain (IsaacGymEnvs' `AnymalTerrain`): its config keys and what they derive, each reward term against a
hand computation, the feet-air-time helper, heading commands, the 188 observations with the height scan and the
noise, the quantities the step feeds the reward, per-terrain-type tracking, standing on the map on both engines, and
train.py with ours and IsaacGymEnvs' own AnymalTerrain.yaml / AnymalTerrainPPO.yaml."""

from __future__ import annotations

import math
import re
import shutil

import numpy as np
import pytest
import torch

from conftest import ROOT, make_task, play_shipped_policy, run_train

IGE_CFG = ROOT / "tests" / "isaacgymenvs_1_5_1" / "cfg"
# A small mixed map: 2 levels x 5 columns (smooth slope, stairs up x 2, stairs down, discrete) of 4 m tiles.
SMALL_MAP = ["task.terrain.numLevels=2", "task.terrain.numTerrains=5", "task.terrain.mapLength=4.0",
             "task.terrain.mapWidth=4.0", "task.terrain.borderSize=1.0"]


@pytest.fixture(scope="module")
def terrain_task():
    task = make_task("AnymalTerrain", 8, "physics=mujoco", *SMALL_MAP)
    yield task
    task.close()


# -- config --------------------------------------------------------------------------------------------------------
def test_config_derives_control_rate_episode_pushes_and_friction():
    from isaacgym_envs import compose

    task = compose(["task=AnymalTerrain"]).task
    env = task.env
    assert (task.sim.dt, task.sim.substeps, env.control.decimation, env.controlFrequencyInv) == (0.02, 4, 4, 1)
    assert env.episodeLength == 1000 and env.numObservations == 188 and task.terrain.type == "mixed"
    assert (task.randomization.push.enabled, task.randomization.push.interval) == (True, 750)  # 15 s at 50 Hz
    friction = task.randomization.physics["friction"]
    assert friction.enabled and friction.range == [0.5, 1.25]
    task = compose(["task=AnymalTerrain", "task.sim.dt=0.005", "task.sim.substeps=1",
                    "task.env.learn.episodeLength_s=10", "task.env.learn.pushRobots=false",
                    "task.env.learn.randomizeFriction=false"]).task
    assert (task.env.controlFrequencyInv, task.env.episodeLength) == (4, 500)  # IsaacGymEnvs' dt 0.005 x decimation 4
    assert not task.randomization.push.enabled and not task.randomization.physics["friction"].enabled


@pytest.mark.parametrize("override, message", [
    ("task.env.control.decimation=3", r"decimation=3 is not allowed: it must be a positive multiple of "
                                      r"task.sim.substeps=4"),
    ("task.env.numObservations=48", r"numObservations=48 is not allowed: AnymalTerrain observes 188 values"),
    ("+task.randomization.push.interval=100", r"push.interval=100 and task.env.learn.pushInterval_s=15.0 \(750 "
                                             r"steps\) disagree"),
    ("task.env.learn.frictionRange=[1.5,0.5]", r"frictionRange=\[1.5, 0.5\] is not allowed"),
    ("task.env.controlFrequencyInv=2", r"controlFrequencyInv=2 and task.env.control.decimation=4"),
])
def test_config_mistakes_are_one_line(override, message):
    from isaacgym_envs import compose
    from isaacgym_envs.utils.errors import ConfigError

    with pytest.raises(ConfigError, match=message):
        compose(["task=AnymalTerrain", override])


def test_isaacgymenvs_file_keeps_its_values():
    from isaacgym_envs import compose

    config = compose(["task=IgeAnymalTerrain", "train=IgeAnymalTerrainPPO"], [IGE_CFG])
    task = config.task
    assert (task.sim.dt, task.sim.substeps, task.env.controlFrequencyInv, task.env.episodeLength) == (0.005, 1, 4, 1000)
    assert task.env.control.stiffness == 80.0 and task.env.randomCommandVelocityRanges.yaw == [-3.14, 3.14]
    assert task.terrain.type == "mixed" and task.terrain.terrainProportions == [0.1, 0.1, 0.35, 0.25, 0.2]
    assert task.randomize is False and task.env.learn.feetAirTimeRewardScale == 1.0


# -- reward terms by hand ------------------------------------------------------------------------------------------
def test_each_reward_term_against_a_hand_computed_value():
    from isaacgym_envs.tasks import anymal_terrain as at

    commands = torch.tensor([[1.0, 0.5, 0.2], [0.05, 0.0, 0.0]])
    lin_vel_b = torch.tensor([[0.8, 0.4, 0.3], [0.0, 0.0, -0.5]])
    ang_vel_b = torch.tensor([[0.7, -0.2, 0.0], [0.0, 0.1, 0.3]])
    gravity_b = torch.tensor([[0.6, 0.0, -0.8], [0.0, 0.0, -1.0]])  # world 0 pitched 36.9 degrees
    torques = torch.tensor([[10.0] * 12, [0.0] * 11 + [80.0]])
    dof_vel, last_dof_vel = torch.zeros(2, 12), torch.zeros(2, 12)
    dof_vel[0, 0], last_dof_vel[0, 0], dof_vel[1, 5] = 2.0, -1.0, 0.5
    first_contact = torch.tensor([[True, False, True, False], [True, True, False, False]])
    swing_time = torch.tensor([[0.7, 0.1, 0.3, 9.0], [0.9, 0.9, 0.0, 0.0]])
    thigh = torch.tensor([[1.5, 0.9, 0.0, 3.0], [0.0, 0.0, 0.0, 0.0]])
    feet = torch.tensor([[[6.0, 0.0, 1.0], [3.0, 4.0, 1.0], [1.0, 0.0, 100.0], [0.0, 0.0, 0.0]],
                         [[0.0, 0.0, 0.0]] * 4])  # |F_xy| 6 > 5 x 1; 5 = 5 x 1 (not above); 1 < 500
    actions, last_actions = torch.zeros(2, 12), torch.zeros(2, 12)
    actions[0, :2], last_actions[1, 3] = torch.tensor([0.5, -0.5]), 1.0
    hip_pos, default_hip = torch.tensor([[0.13, 0.03, -0.03, -0.23], [0.03, 0.03, -0.03, -0.03]]), \
        torch.tensor([0.03, 0.03, -0.03, -0.03])
    expected = {
        "lin_vel_xy": (at.lin_vel_xy_tracking(lin_vel_b, commands), [math.exp(-0.05 / 0.25), math.exp(-0.0025 / 0.25)]),
        "ang_vel_z": (at.ang_vel_z_tracking(ang_vel_b, commands), [math.exp(-0.04 / 0.25), math.exp(-0.09 / 0.25)]),
        "lin_vel_z": (at.lin_vel_z(lin_vel_b), [0.09, 0.25]),
        "ang_vel_xy": (at.ang_vel_xy(ang_vel_b), [0.53, 0.01]),
        "orientation": (at.orientation(gravity_b), [0.36, 0.0]),
        "torque": (at.torque(torques), [1200.0, 6400.0]),
        "joint_acc": (at.joint_acc(dof_vel, last_dof_vel), [9.0, 0.25]),
        "base_height": (at.base_height(torch.tensor([0.42, 0.52])), [0.01, 0.0]),
        # world 0: two landings, (0.7 - 0.5) + (0.3 - 0.5); world 1: command 0.05 m/s < 0.1: nothing
        "feet_air_time": (at.feet_air_time(first_contact, swing_time, commands), [0.0, 0.0]),
        "collision": (at.collision(thigh), [2.0, 0.0]),
        "stumble": (at.stumble(feet), [1.0, 0.0]),
        "action_rate": (at.action_rate(actions, last_actions), [0.5, 1.0]),
        "hip": (at.hip(hip_pos, default_hip), [0.3, 0.0]),
    }
    for name, (value, hand) in expected.items():
        torch.testing.assert_close(value, torch.tensor(hand), atol=1e-6, rtol=1e-5, msg=name)
    swing_time[0, 0] = 0.9  # (0.9 - 0.5) + (0.3 - 0.5) = 0.2 s
    torch.testing.assert_close(at.feet_air_time(first_contact, swing_time, commands), torch.tensor([0.2, 0.0]))


def test_terms_are_scaled_clipped_and_summed():
    from isaacgym_envs.tasks import anymal_terrain as at

    n = 2
    q = {"lin_vel_b": torch.zeros(n, 3), "ang_vel_b": torch.zeros(n, 3), "commands": torch.zeros(n, 3),
         "projected_gravity_b": torch.tensor([[0.0, 0.0, -1.0]] * n), "torques": torch.tensor([[0.0], [100.0]]),
         "dof_vel": torch.zeros(n, 12), "last_dof_vel": torch.zeros(n, 12), "base_height": torch.full((n,), 0.52),
         "first_contact": torch.zeros(n, 4, dtype=torch.bool), "swing_time": torch.zeros(n, 4),
         "thigh_force_norm": torch.zeros(n, 4), "foot_force_w": torch.zeros(n, 4, 3), "actions": torch.zeros(n, 12),
         "last_actions": torch.zeros(n, 12), "hip_pos": torch.zeros(n, 4), "default_hip_pos": torch.zeros(4)}
    scales = {name: 0.0 for name in at.REWARD_TERMS} | {"lin_vel_xy": 0.02, "ang_vel_z": 0.01, "torque": -1e-5,
                                                          "termination": -0.4}
    terms = at.anymal_terrain_reward(q, torch.tensor([False, True]), scales)
    assert list(terms) == [*at.REWARD_TERMS, "clip", "termination"]
    torch.testing.assert_close(terms["torque"], torch.tensor([0.0, -0.1]))
    torch.testing.assert_close(terms["clip"], torch.tensor([0.0, 0.07]))  # -0.1 + 0.03 lifted to 0
    torch.testing.assert_close(torch.stack(list(terms.values())).sum(0), torch.tensor([0.03, -0.4]))


# -- helpers: feet air time, heading commands ----------------------------------------------------------------------
def test_feet_air_time_rewards_the_first_contact_after_a_swing():
    from isaacgym_envs.tasks.base.contacts import FeetAirTime

    feet = FeetAirTime(1, 2, torch.device("cpu"))
    contacts = [[True, True], [False, True], [False, True], [False, True], [True, True], [True, False]]
    firsts, swings = [], []
    for contact in contacts:
        first, swing = feet.update(torch.tensor([contact]), 0.02)
        firsts.append(first[0].tolist())
        swings.append(round(float(swing[0, 0]), 4))
    # foot 0 leaves after step 0 and lands on step 4 after 3 steps in the air: its swing is 4 x 0.02 s there
    assert [f[0] for f in firsts] == [False, False, False, False, True, False] and swings[4] == 0.08
    assert [f[1] for f in firsts] == [False] * 6 and float(feet.air_time[0, 1]) == pytest.approx(0.02)
    feet.reset(torch.tensor([True]))
    assert float(feet.air_time.abs().sum()) == 0.0


def test_heading_commands_turn_toward_the_drawn_heading():
    from isaacgym_envs.tasks.anymal_terrain import HeadingCommands, TerrainCommandsConfig, wrap_to_pi

    torch.testing.assert_close(wrap_to_pi(torch.tensor([3.5, -3.5, 0.5, 2 * math.pi])),
                               torch.tensor([3.5 - 2 * math.pi, 2 * math.pi - 3.5, 0.5, 0.0]))
    yaw = torch.tensor([0.0, math.pi / 2, 3.0])
    quat = torch.stack([torch.cos(yaw / 2), torch.zeros(3), torch.zeros(3), torch.sin(yaw / 2)], -1)
    commands = HeadingCommands(TerrainCommandsConfig(zero_below=0.0), [[-1, 1], [-1, 1], [-3.14, 3.14]], 3,
                               torch.Generator().manual_seed(0), 0.02, quat)
    commands.resample(torch.ones(3, dtype=torch.bool))
    commands.heading.copy_(torch.tensor([0.4, 0.0, -3.0]))
    commands.follow_heading()
    # 0.5 x wrap(heading - yaw), clipped to +-1: 0.2; -pi/4; wrap(-6) = 0.283 -> 0.142
    expected = [0.2, -math.pi / 4, 0.5 * (2 * math.pi - 6.0)]
    torch.testing.assert_close(commands.command[:, 2], torch.tensor(expected), atol=1e-5, rtol=1e-5)
    fixed = HeadingCommands(TerrainCommandsConfig(fixed=[1.0, 0.0, 0.3]), [[-1, 1]] * 3, 3,
                            torch.Generator().manual_seed(0), 0.02, quat)
    fixed.resample(torch.ones(3, dtype=torch.bool))
    fixed.follow_heading()  # a fixed command is a yaw rate
    assert fixed.command.tolist() == [[1.0, 0.0, pytest.approx(0.3)]] * 3


# -- the task on the map -------------------------------------------------------------------------------------------
def test_observation_has_the_scan_and_the_uniform_noise(terrain_task):
    from isaacgym_envs.tasks.anymal_terrain import AnymalTerrain

    task = terrain_task
    obs = task.reset()["obs"]
    assert obs.shape == (8, 188) and task.num_obs == 188
    assert task.obs_slices["height_scan"] == slice(36, 176) and task.obs_slices["prev_actions"] == slice(176, 188)
    assert list(task.observation_terms()) == [name for name, _ in task.obs_layout if name != "height_scan"] + [
        "height_scan"]
    clean = torch.cat([task.observation_terms()[name] for name, _ in task.obs_layout], -1)
    robot = task.robot
    scan = task.terrain.height_scan(robot.root_pos_w, robot.root_quat_w, *_points())
    torch.testing.assert_close(clean[:, 36:176], torch.clamp(scan - 0.5, -1, 1) * 5.0)
    halfwidth = torch.tensor(AnymalTerrain.observation_noise(task.cfg))
    # IsaacGymEnvs' noise_scale_vec: lin vel 0.1 x 2, ang vel 0.2 x 0.25, gravity 0.05, commands 0, dof pos 0.01,
    # dof vel 1.5 x 0.05, heights 0.06 x 5, actions 0
    expected = [0.2] * 3 + [0.05] * 3 + [0.05] * 3 + [0.0] * 3 + [0.01] * 12 + [0.075] * 12 + [0.3] * 140 + [0.0] * 12
    torch.testing.assert_close(halfwidth, torch.tensor(expected))
    difference = (task.obs_buf - clean).abs()
    assert (difference <= halfwidth + 1e-5).all() and (difference[:, halfwidth > 0] > 0).float().mean() > 0.99


def _points():
    from isaacgym_envs.terrain import MEASURED_POINTS_X, MEASURED_POINTS_Y

    return MEASURED_POINTS_X, MEASURED_POINTS_Y


def test_step_feeds_the_reward_its_quantities(terrain_task):
    from isaacgym_envs.tasks.anymal_terrain import anymal_terrain_reward
    from isaacgym_envs.utils.rotations import quat_rotate_inverse

    task = terrain_task
    task.reset()
    for _ in range(3):
        task.step(torch.rand(8, 12, generator=torch.Generator().manual_seed(1)) * 2 - 1)
    before = {"air": task.feet_air_time.air_time.clone(), "last_actions": task.last_actions.clone(),
              "last_dof_vel": task.last_dof_vel.clone()}
    robot = task.robot
    quat = robot.root_quat_w.clone()
    task.compute_reward()
    foot = -task.sim.sensordata.view(8, 9, 4)[:, 5:, 1:]  # the foot sensors' netforce, negated: on the foot
    contact = foot[..., 2] > 1.0
    lin_vel_b = quat_rotate_inverse(quat, robot.root_lin_vel_w)
    expected = anymal_terrain_reward({
        "lin_vel_b": lin_vel_b, "ang_vel_b": robot.root_ang_vel_b, "commands": task.commands.command,
        "projected_gravity_b": quat_rotate_inverse(quat, torch.tensor([[0.0, 0.0, -1.0]] * 8)),
        "torques": task.sim.actuator_force, "dof_vel": robot.dof_vel, "last_dof_vel": before["last_dof_vel"],
        "base_height": robot.root_pos_w[:, 2] - task.terrain.ground_height(),
        "first_contact": (before["air"] > 0) & contact, "swing_time": before["air"] + task.dt,
        "thigh_force_norm": task.sim.sensordata.view(8, 9, 4)[:, 1:5, 1:].norm(dim=-1), "foot_force_w": foot,
        "actions": task.actions, "last_actions": before["last_actions"], "hip_pos": robot.dof_pos[:, [0, 3, 6, 9]],
        "default_hip_pos": torch.tensor([0.03, 0.03, -0.03, -0.03])},
        task.sim.sensordata.view(8, 9, 4)[:, 0, 1:].norm(dim=-1) > 1.0,
        {name: value for name, value in task.reward_scales.items()})
    for name, value in expected.items():
        torch.testing.assert_close(task.reward_terms[name], value, atol=1e-6, rtol=1e-5, msg=name)
    assert task.reward_scales["feet_air_time"] == pytest.approx(0.02) and task.dt == pytest.approx(0.02)
    torch.testing.assert_close(task.feet_air_time.air_time, (before["air"] + task.dt) * ~contact)


def test_tracking_errors_are_logged_per_terrain_type(terrain_task):
    task = terrain_task
    task.reset()
    task.pop_log_scalars()
    for _ in range(5):
        task.step(torch.zeros(8, 12))
    logged = task.pop_log_scalars()
    types = [name for name in ("smooth_slope", "stairs_up", "stairs_down", "discrete")
             if f"tracking/lin_vel_error/{name}" in logged]
    assert types and all(f"tracking/yaw_rate_error/{name}" in logged for name in types)
    counts = torch.bincount(task.terrain.terrain_type(), minlength=6).float()
    names = ("smooth_slope", "rough_slope", "stairs_up", "stairs_down", "discrete", "stepping_stones")
    weighted = sum(counts[i] * logged.get(f"tracking/lin_vel_error/{name}", 0.0) for i, name in enumerate(names))
    assert float(weighted / counts.sum()) == pytest.approx(logged["tracking/lin_vel_error"], rel=1e-4)
    assert {"reward_terms/feet_air_time", "reward_terms/collision", "terrain/level_mean"} <= set(logged)


def test_step_makes_no_host_sync(terrain_task):
    """Heading commands, the height scan, contacts, air time, noise, per-type sums, randomization and a reset:
    no tensor reaches the host in a step (tests/test_no_host_sync.py's guard)."""
    from test_no_host_sync import host_syncs_forbidden

    task = terrain_task
    task.reset()
    actions = torch.rand(task.num_envs, task.num_actions) * 2 - 1
    task.step(actions)
    task.progress_buf[0] = task.max_episode_length - 1  # include a reset in the guarded steps
    with host_syncs_forbidden():
        for _ in range(3):
            task.step(actions)
    assert task.progress_buf[0] == 2


@pytest.mark.parametrize("physics", ["mujoco", "warp"])
def test_zero_actions_stand_on_the_map_on_both_engines(physics, terrain_task):
    """From the reset pose on each tile's flat centre, zero actions keep the base up for 1.5 s, after which (the drop
    has settled) the ground pushes the feet up (force_on_w z > 0) with the robot's weight."""
    task = terrain_task if physics == "mujoco" else make_task("AnymalTerrain", 4, "physics=warp", *SMALL_MAP)
    try:
        n = task.num_envs
        task.reset()
        for _ in range(75):
            _, _, done, _ = task.step(torch.zeros(n, 12))
            assert not done.any()
        assert (task.robot.height() > 0.4).all()
        vertical = task.foot_contacts.force_on_w()[..., 2]
        assert (vertical > 0).all()
        weight = float(task.mj_model.body_mass.sum()) * 9.81
        np.testing.assert_allclose(vertical.sum(-1).numpy(), weight, rtol=0.15)  # masses x U(0.9, 1.1)
    finally:
        if task is not terrain_task:
            task.close()


# -- train.py ------------------------------------------------------------------------------------------------------
def test_anymal_terrain_ppo_trains_resumes_its_levels_and_plays_back_with_tracking_per_type(tmp_path):
    """cfg/train/AnymalTerrainPPO.yaml derives its minibatch (num_envs x 24 / 6); the checkpoint carries the worlds'
    terrain levels and a resumed run starts from them; playback's summary line gives the tracking errors next to the
    reward, overall and per terrain type."""
    proc = run_train("task=AnymalTerrain", "num_envs=8", "max_iterations=2", *SMALL_MAP,
                     f"hydra.run.dir={tmp_path / 'run'}")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "training finished: 2 epochs" in proc.stdout
    checkpoint = next((tmp_path / "run" / "nn").glob("last_*.pth"))
    levels = torch.load(checkpoint, map_location="cpu", weights_only=False)["env_state"]["terrain"]["level"]
    assert levels.shape == (8,)
    resume = run_train("task=AnymalTerrain", "num_envs=8", "max_iterations=3", f"checkpoint={checkpoint}", *SMALL_MAP,
                       f"hydra.run.dir={tmp_path / 'resume'}")
    assert resume.returncode == 0, resume.stdout[-2000:] + resume.stderr[-3000:]
    mean = levels.float().mean()
    assert f"resumed the terrain curriculum from the checkpoint: level mean {mean:.2f}" in resume.stdout
    play = run_train("task=AnymalTerrain", "num_envs=8", "test=True", f"checkpoint={checkpoint}", "test_steps=20",
                     *SMALL_MAP, f"hydra.run.dir={tmp_path / 'play'}")
    assert play.returncode == 0, play.stdout[-2000:] + play.stderr[-3000:]
    line = next(line for line in play.stdout.splitlines() if line.startswith("playback:"))
    assert "running reward" in line and "; tracking/lin_vel_error " in line and "; tracking/yaw_rate_error " in line
    assert re.search(r"; tracking/lin_vel_error/(stairs_up|stairs_down|discrete|smooth_slope) [\d.]+", line), line


def test_video_frames_show_the_commanded_velocity(terrain_task):
    """render_arrows: the commanded xy velocity (green) and the base's (blue) from 0.3 m above the base, turned by
    its yaw into the world frame; OpenGL clips draw them."""
    task = terrain_task
    task.reset()
    task.robot.root_quat_w[1] = torch.tensor([math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)])  # yaw 90 deg
    task.robot.root_lin_vel_w[1] = torch.tensor([0.2, -0.1, 0.0])
    task.commands.command[1] = torch.tensor([1.0, 0.5, 0.3])
    pos = task.robot.root_pos_w[1].tolist()
    (start, commanded, green), (_, actual, blue) = task.render_arrows(1)
    np.testing.assert_allclose(start, [pos[0], pos[1], pos[2] + 0.3], rtol=1e-6)
    np.testing.assert_allclose(commanded, [pos[0] - 0.5, pos[1] + 1.0, pos[2] + 0.3], atol=1e-6)
    np.testing.assert_allclose(actual, [pos[0] + 0.2, pos[1] - 0.1, pos[2] + 0.3], atol=1e-6)
    assert green[1] > 0.5 and blue[2] > 0.5
    from isaacgym_envs.render import FrameRenderer, available_gl_backend

    if available_gl_backend()[0] is None:
        pytest.skip("no offscreen OpenGL here")
    task.commands.command[0] = torch.tensor([1.0, 0.0, 0.0])  # the clip shows world 0
    renderer = FrameRenderer(task, camera="track")  # the free camera frames the whole map: the robot is a dot
    try:
        frame = renderer.render()
    finally:
        renderer.close()
    commanded_green = (frame[..., 1] > 150) & (frame[..., 0] < 80) & (frame[..., 2] < 80)
    assert commanded_green.sum() > 20


def test_isaacgymenvs_anymal_terrain_files_train_unchanged(tmp_path):
    """IsaacGymEnvs' AnymalTerrain.yaml and AnymalTerrainPPO.yaml (tests/isaacgymenvs_1_5_1/); the overrides only
    shrink the run (its minibatch of 16384 needs a multiple of 2048 worlds) and the map."""
    cfg = tmp_path / "my_cfg"
    shutil.copytree(IGE_CFG, cfg)
    small = [o.replace("task.terrain.", "task.env.terrain.") for o in SMALL_MAP if "borderSize" not in o]  # its block
    proc = run_train("task=IgeAnymalTerrain", "train=IgeAnymalTerrainPPO", "num_envs=8", "max_iterations=2",
                     "train.params.config.minibatch_size=64", *small, flags=("-cd", str(cfg)))
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "training finished: 2 epochs" in proc.stdout
    task_file = str(cfg / "task" / "IgeAnymalTerrain.yaml")
    assert f"note: task.env.{{urdfAsset,viewer}} ({task_file}) are ignored here" in proc.stdout
    assert f"note: task.env.terrain.slopeTreshold=0.5 ({task_file}) is ignored here" in proc.stdout


def test_shipped_policy_climbs_on_every_terrain_type():
    """assets/policies/AnymalTerrain.pth (docs/tasks.md#anymalterrain: MuJoCo Warp, 4096 envs, 1227 epochs on an H100
    then an H200) on MuJoCo C, from the terrain levels saved in it (mean 5.05 of 10): 500 steps at 64 envs track
    within 0.2 m/s and 0.3 rad/s on smooth slopes (measured 0.136 / 0.134) and within 0.6 m/s on every type (worst:
    stairs up, 0.419). Fails if the height scan, the map, the curriculum state or the engines drift from training."""
    figures, out = play_shipped_policy("AnymalTerrain", "num_envs=64", "test_steps=500", "physics=mujoco")
    level = float(re.search(r"resumed the terrain curriculum from the checkpoint: level mean ([\d.]+)", out)[1])
    assert level >= 5, out[-2000:]
    types = ("smooth_slope", "rough_slope", "stairs_up", "stairs_down", "discrete")
    lin = {t: figures[f"tracking/lin_vel_error/{t}"] for t in types}  # a KeyError: a type missing from the line
    assert lin["smooth_slope"] < 0.2 and figures["tracking/yaw_rate_error/smooth_slope"] < 0.3, figures
    assert all(error < 0.6 for error in lin.values()), figures
