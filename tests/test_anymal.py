"""Anymal (ANYmal C to velocity commands, IsaacGymEnvs' `Anymal`): the model on both engines, standing still, the
observation and reward terms against hand computations on built states, the command sampler, the base-contact
termination, the config keys, and IsaacGymEnvs' own Anymal.yaml / AnymalPPO.yaml through train.py."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
import torch

from conftest import ROOT, make_task, play_shipped_policy, run_train

IGE_CFG = ROOT / "tests" / "isaacgymenvs_1_5_1" / "cfg"


@pytest.fixture(scope="module")
def anymal():
    task = make_task("Anymal", 8, "physics=mujoco")
    yield task
    task.close()


@pytest.fixture(scope="module")
def anymal_warp():
    task = make_task("Anymal", 4, "physics=warp")
    yield task
    task.close()


def _rotation(quat: np.ndarray) -> np.ndarray:
    """Rotation matrices (N, 3, 3), body -> world, of unit quaternions (N, 4) w, x, y, z, written out."""
    w, x, y, z = quat.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def _build_state(task, seed: int = 0) -> None:
    """Random base orientations and velocities, joint states, commands and previous actions."""
    g = torch.Generator().manual_seed(seed)
    n = task.num_envs
    quat = torch.randn(n, 4, generator=g)
    task.robot.root_quat_w.copy_(quat / quat.norm(dim=-1, keepdim=True))
    task.robot.root_pos_w.copy_(torch.tensor([0.0, 0.0, 0.55]) + 0.1 * torch.randn(n, 3, generator=g))
    task.robot.root_lin_vel_w.copy_(torch.randn(n, 3, generator=g))
    task.robot.root_ang_vel_b.copy_(torch.randn(n, 3, generator=g))
    task.robot.dof_pos.copy_(task.default_dof_pos + 0.3 * torch.randn(n, 12, generator=g))
    task.robot.dof_vel.copy_(3.0 * torch.randn(n, 12, generator=g))
    task.commands.command.copy_(torch.randn(n, 3, generator=g))
    task.actions.copy_(torch.rand(n, 12, generator=g) * 2 - 1)


# -- the model on both engines -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("engine", ["anymal", "anymal_warp"])
def test_zero_actions_stand_for_one_second_on_both_engines(engine, request):
    """From IsaacGymEnvs' reset (0.62 m, joints at default x U(0.5, 1.5)), zero actions hold the default pose: the
    base stays up and no episode ends for 50 control steps (1 s), with the feet, and only the feet, on the ground
    once it has landed. A foot's contact flickers at times, on every engine (the feet's share of these steps on the
    ground, worst world / mean: 0.69 / 0.92 on MuJoCo C's batch engine, 0.83 / 0.94 on its rollout engine, 0.88 /
    0.93 on MuJoCo Warp), so the feet are counted over the last 30 steps."""
    task = request.getfixturevalue(engine)
    obs = task.reset()["obs"]
    assert obs.shape == (task.num_envs, 48) and task.num_obs == 48 and task.num_actions == 12
    lowest, on_ground = math.inf, []
    for step in range(50):
        obs, _, done, _ = task.step(torch.zeros(task.num_envs, 12))
        assert not done.any() and (task.termination_contacts.found == 0).all()
        lowest = min(lowest, float(task.robot.root_pos_w[:, 2].min()))
        if step >= 20:  # found contacts of the four foot sensors
            on_ground.append(task.sim.sensordata.view(task.num_envs, 9, 4)[:, 5:, 0] > 0)
    assert torch.isfinite(obs["obs"]).all() and (task.progress_buf == 50).all()
    assert lowest > 0.4, lowest  # standing height about 0.5 m; the base box's bottom is 0.09 m below its centre
    per_world = torch.stack(on_ground).float().mean((0, 2))  # of the four feet over the steps, (N,)
    assert per_world.min() >= 0.6 and per_world.mean() >= 0.9, per_world
    assert task.physics == ("warp" if engine == "anymal_warp" else "mujoco")


def test_model_order_gains_and_colliders(anymal):
    m = anymal.mj_model
    assert anymal.actuated_joint_names() == anymal.joint_names
    assert anymal.joint_names[:3] == ["LF_HAA", "LF_HFE", "LF_KFE"] and anymal.joint_names[3] == "LH_HAA"
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], 85.0)
    np.testing.assert_allclose(m.actuator_biasprm[:, 1:3], np.tile([-85.0, -2.0], (12, 1)))
    np.testing.assert_allclose(m.actuator_forcerange, np.tile([-80.0, 80.0], (12, 1)))
    default = anymal.default_dof_pos.double().numpy()
    np.testing.assert_allclose(m.actuator_ctrlrange, np.stack([default - 0.5, default + 0.5], -1), atol=1e-7)
    colliding = [i for i in range(m.ngeom) if m.geom_contype[i] or m.geom_conaffinity[i]]
    types = {int(m.geom_type[i]) for i in colliding}
    assert types <= {int(mujoco_type) for mujoco_type in _primitive_types()}  # no mesh colliders
    assert m.body_mass.sum() == pytest.approx(44.965, abs=1e-3)


def _primitive_types():
    import mujoco

    g = mujoco.mjtGeom
    return (g.mjGEOM_PLANE, g.mjGEOM_SPHERE, g.mjGEOM_CAPSULE, g.mjGEOM_BOX)


# -- observations and rewards against hand computations ----------------------------------------------------------------
def test_observation_terms_match_a_hand_computation(anymal):
    _build_state(anymal)
    anymal.compute_observations()
    q = anymal.robot.root_quat_w.double().numpy()
    rot = _rotation(q)
    body = lambda v: np.einsum("nji,nj->ni", rot, v)  # noqa: E731  world -> base frame: R^T v
    v_w = anymal.robot.root_lin_vel_w.double().numpy()
    expected = {
        "root_lin_vel_b": body(v_w) * 2.0,
        "root_ang_vel_b": anymal.robot.root_ang_vel_b.double().numpy() * 0.25,
        "projected_gravity_b": body(np.tile([0.0, 0.0, -1.0], (anymal.num_envs, 1))),
        "commands": anymal.commands.command.double().numpy() * np.array([2.0, 2.0, 0.25]),
        "dof_pos": (anymal.robot.dof_pos - anymal.default_dof_pos).double().numpy(),
        "dof_vel": anymal.robot.dof_vel.double().numpy() * 0.05,
        "prev_actions": anymal.actions.double().numpy(),
    }
    obs = anymal.obs_buf.double().numpy()
    assert [name for name, _ in anymal.obs_layout] == list(expected)
    for name, value in expected.items():
        np.testing.assert_allclose(obs[:, anymal.obs_slices[name]], value, atol=2e-5, err_msg=name)
    assert anymal.obs_slices["commands"] == slice(9, 12) and anymal.obs_slices["prev_actions"] == slice(36, 48)


def test_reward_terms_against_hand_computed_values():
    from isaacgym_envs.tasks.anymal import anymal_reward

    commands = torch.tensor([[1.0, 0.5, 0.2], [0.0, 0.0, 0.0]])
    lin_vel_b = torch.tensor([[0.8, 0.4, 0.3], [0.0, 0.0, -0.5]])
    ang_vel_b = torch.tensor([[0.7, -0.2, 0.0], [0.0, 0.0, 0.0]])
    torques = torch.tensor([[10.0] * 12, [80.0] * 12])
    dt = 0.02
    terms = anymal_reward(lin_vel_b, ang_vel_b, commands, torques, lin_vel_xy_scale=1.0 * dt,
                          ang_vel_z_scale=0.5 * dt, torque_scale=-0.000025 * dt)
    # world 0: xy error 0.2^2 + 0.1^2 = 0.05, yaw error 0.2^2 = 0.04, sum of squared torques 1200
    # world 1: perfect tracking, sum of squared torques 76800: the total is negative and clipped to 0
    expected = {
        "lin_vel_xy": [math.exp(-0.05 / 0.25) * 0.02, 0.02],
        "ang_vel_z": [math.exp(-0.04 / 0.25) * 0.01, 0.01],
        "torque": [-1200 * 5e-7, -76800 * 5e-7],
        "clip": [0.0, 76800 * 5e-7 - 0.03],
    }
    assert list(terms) == list(expected)
    for name, value in expected.items():
        torch.testing.assert_close(terms[name], torch.tensor(value), atol=1e-7, rtol=1e-5, msg=name)
    total = torch.stack(list(terms.values())).sum(0)
    torch.testing.assert_close(total, torch.tensor([0.02 * math.exp(-0.2) + 0.01 * math.exp(-0.16) - 6e-4, 0.0]))


def test_step_feeds_base_frame_velocities_torques_and_dt_scaled_weights(anymal):
    from isaacgym_envs.tasks.anymal import anymal_reward

    anymal.reset()
    anymal.step(torch.zeros(anymal.num_envs, 12))
    _build_state(anymal, seed=1)
    anymal.pop_log_scalars()  # start this test's epoch
    command = anymal.commands.command.clone()
    anymal.compute_reward()
    anymal.add_tracking(torch.ones(anymal.num_envs, dtype=torch.bool))  # what the step does once the guard has run
    rot = _rotation(anymal.robot.root_quat_w.double().numpy())
    v_b = torch.tensor(np.einsum("nji,nj->ni", rot, anymal.robot.root_lin_vel_w.double().numpy()), dtype=torch.float32)
    w_b = anymal.robot.root_ang_vel_b
    expected = anymal_reward(v_b, w_b, command, anymal.sim.actuator_force, lin_vel_xy_scale=0.02,
                             ang_vel_z_scale=0.01, torque_scale=-5e-7)
    for name, value in expected.items():
        torch.testing.assert_close(anymal.reward_terms[name], value, atol=1e-6, rtol=1e-5, msg=name)
    torch.testing.assert_close(anymal.rew_buf, torch.stack(list(expected.values())).sum(0), atol=1e-6, rtol=1e-5)
    logged = anymal.pop_log_scalars()
    lin_error = (v_b[:, :2] - command[:, :2]).norm(dim=-1).mean()
    yaw_error = (w_b[:, 2] - command[:, 2]).abs().mean()
    assert logged["tracking/lin_vel_error"] == pytest.approx(float(lin_error), rel=1e-5)
    assert logged["tracking/yaw_rate_error"] == pytest.approx(float(yaw_error), rel=1e-5)
    assert logged["commands/lin_vel_x_abs"] == pytest.approx(float(command[:, 0].abs().mean()), rel=1e-5)
    assert {f"reward_terms/{name}" for name in expected} <= set(logged)


def test_the_tracking_means_leave_out_worlds_the_health_guard_ends(anymal):
    """A world launched past task.sim.max_qvel is reset by the health guard; its speed (the engine's blow-up, not the
    policy's tracking) stays out of tracking/lin_vel_error, which the other worlds' errors make."""
    anymal.reset()
    anymal.health.max_unstable_fraction = 1.0
    try:
        anymal.step(torch.zeros(anymal.num_envs, 12))
        anymal.pop_log_scalars()
        anymal.sim.qvel[3, 0] = 10.0 * anymal.cfg.sim.max_qvel  # the base launched along x at 10 km/s
        _, _, done, _ = anymal.step(torch.zeros(anymal.num_envs, 12))
        errors = anymal._step_errors.clone()
        logged = anymal.pop_log_scalars()
        assert done[3] and bool(anymal.unstable_buf[3]) and int(anymal.unstable_buf.sum()) == 1
        assert errors[0, 3] > anymal.cfg.sim.max_qvel  # the step saw the launch, the mean leaves it out
        kept = torch.arange(anymal.num_envs) != 3
        assert logged["tracking/lin_vel_error"] == pytest.approx(float(errors[0, kept].mean()), rel=1e-5)
        assert logged["health/nonfinite_worlds"] == 1.0
    finally:
        anymal.health.max_unstable_fraction = anymal.cfg.sim.max_unstable_fraction


def test_the_fall_fraction_counts_terminations_among_the_episodes_that_ended(anymal):
    """tracking/fall_fraction: of the episodes ended since the last log, those ended by a termination (a fall), not a
    time-out; the first reset ends no episode. Playback prints it with the tracking errors (G1's < 5% target)."""
    anymal.reset()
    anymal.pop_log_scalars()
    assert "tracking/fall_fraction" not in anymal.pop_log_scalars()  # no episode ended: nothing to divide
    anymal.progress_buf.fill_(10)
    anymal.timeout_buf.copy_(torch.tensor([True, False, False, True, False, False, False, False]))
    anymal.reset_envs(torch.tensor([True, True, True, True, False, False, False, False]))
    assert anymal.pop_log_scalars()["tracking/fall_fraction"] == pytest.approx(2 / 4)
    anymal.timeout_buf.zero_()


# -- commands ----------------------------------------------------------------------------------------------------------
def _commands(n: int, control_dt: float = 0.02, **cfg):
    from isaacgym_envs.tasks.base.commands import CommandsConfig, VelocityCommands

    generator = torch.Generator().manual_seed(0)
    return VelocityCommands(CommandsConfig(**cfg), [[-2.0, 2.0], [-1.0, 1.0], [-0.5, 1.5]], n, generator, control_dt)


def test_command_draws_stay_in_their_ranges_and_a_fraction_stands():
    commands = _commands(20000, standing_fraction=0.3)
    commands.resample(torch.ones(20000, dtype=torch.bool))
    c = commands.command
    standing = (c == 0).all(-1)
    assert abs(float(standing.float().mean()) - 0.3) < 0.015
    moving = c[~standing]
    for i, (low, high) in enumerate([(-2.0, 2.0), (-1.0, 1.0), (-0.5, 1.5)]):
        assert low <= float(moving[:, i].min()) < low + 0.01 and high - 0.01 < float(moving[:, i].max()) <= high
        assert float(moving[:, i].mean()) == pytest.approx((low + high) / 2, abs=0.03)
    commands.step(torch.ones(20000, dtype=torch.long))
    logged = commands.log_scalars()
    assert logged["commands/standing_fraction"] == pytest.approx(float(standing.float().mean()))
    assert logged["commands/lin_vel_x_abs"] == pytest.approx(float(c[:, 0].abs().mean()), rel=1e-5)


def test_a_forward_fraction_of_draws_walks_straight_ahead():
    """mjlab's rel_forward_envs: vx = max(|vx|, 0.3) m/s, no vy, no yaw rate; standing draws stay zero."""
    commands = _commands(20000, standing_fraction=0.1, forward_fraction=0.2)
    commands.resample(torch.ones(20000, dtype=torch.bool))
    c = commands.command
    standing = (c == 0).all(-1)
    forward = ~standing & (c[:, 1] == 0) & (c[:, 2] == 0)
    assert abs(float(standing.float().mean()) - 0.1) < 0.01
    assert abs(float(forward.float().mean()) - 0.2 * 0.9) < 0.015  # standing wins where both fall
    assert float(c[forward, 0].min()) >= 0.3 and float(c[forward, 0].max()) <= 2.0
    moving = ~standing & ~forward
    assert float(c[moving, 0].min()) < -1.9  # the others keep the full ranges
    from isaacgym_envs.tasks.base.commands import HeadingCommandsConfig
    from isaacgym_envs.utils.errors import ConfigError
    with pytest.raises(ConfigError, match="forward_fraction=0.2 is not allowed with heading_command true"):
        HeadingCommandsConfig(forward_fraction=0.2)


def test_commands_resample_only_masked_worlds_on_time_and_zero_slow_ones():
    commands = _commands(6, resampling_time=0.1)  # 5 control steps of 0.02 s
    commands.resample(torch.ones(6, dtype=torch.bool))
    before = commands.command.clone()
    commands.resample(torch.tensor([True, False, False, False, False, False]))
    assert not torch.equal(commands.command[0], before[0]) and torch.equal(commands.command[1:], before[1:])
    before = commands.command.clone()
    commands.step(torch.tensor([0, 3, 4, 6, 9, 11]))  # nobody's 5 steps are up
    assert torch.equal(commands.command, before)
    commands.step(torch.tensor([5, 10, 4, 6, 9, 15]))
    changed = (commands.command != before).any(-1)
    assert changed.tolist() == [True, True, False, False, False, True]
    slow = _commands(5000, zero_below=1.0)
    slow.resample(torch.ones(5000, dtype=torch.bool))
    speed = slow.command[:, :2].norm(dim=-1)
    assert (speed[speed > 0] >= 1.0).all() and ((slow.command == 0).all(-1) == (speed == 0)).all()
    fixed = _commands(3, fixed=[1.0, 0.0, 0.5])
    fixed.resample(torch.tensor([True, False, True]))
    assert fixed.command.tolist() == [[1.0, 0.0, 0.5], [0.0, 0.0, 0.0], [1.0, 0.0, 0.5]]


def test_fixed_commands_from_the_command_line_reach_the_observation():
    task = make_task("Anymal", 2, "physics=mujoco", "task.env.commands.fixed=[1.0,-0.5,0.4]")
    try:
        obs = task.reset()["obs"]
        torch.testing.assert_close(obs[:, task.obs_slices["commands"]], torch.tensor([[2.0, -1.0, 0.1]] * 2))
    finally:
        task.close()


# -- terminations ------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("engine", ["anymal", "anymal_warp"])
def test_a_base_on_the_ground_ends_the_episode(engine, request):
    task = request.getfixturevalue(engine)
    task.reset()
    task.step(torch.zeros(task.num_envs, 12))
    task.robot.root_quat_w[0] = torch.tensor([0.0, 1.0, 0.0, 0.0])  # upside down, resting on the base box (0.09 m)
    task.robot.root_pos_w[0, 2] = 0.088
    _, _, done, extras = task.step(torch.zeros(task.num_envs, 12))
    assert done.tolist() == [True] + [False] * (task.num_envs - 1)
    assert not extras["time_outs"].any()  # a termination, not a time-out
    assert float(task.robot.root_pos_w[0, 2]) == pytest.approx(0.62)  # reset to the start pose


def test_contact_sensors_terminate_on_any_of_base_and_thighs():
    import mujoco

    from isaacgym_envs import ASSETS_DIR
    from isaacgym_envs.tasks.anymal import TERMINATION_SENSORS
    from isaacgym_envs.tasks.base.contacts import ContactSensors

    m = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / "anymal_c" / "anymal_c.xml"))
    data = torch.zeros(3, m.nsensordata)
    contacts = ContactSensors(m, data, TERMINATION_SENSORS, "test")
    assert contacts.force.shape == (3, 5, 3)
    data.view(3, 9, 4)[1, 3, 1:] = torch.tensor([0.6, 0.0, 0.9])  # RF thigh: 1.08 N
    data.view(3, 9, 4)[2, 0, 1:] = torch.tensor([0.5, 0.5, 0.5])  # base: 0.87 N, under IsaacGymEnvs' 1 N
    data.view(3, 9, 4)[0, 5, 1:] = torch.tensor([0.0, 0.0, 300.0])  # a foot: never terminates
    assert contacts.any_above(1.0).tolist() == [False, True, False]
    with pytest.raises(ValueError, match="no contact sensor named 'nose_contact'"):
        ContactSensors(m, data, ["nose_contact"], "test")


# -- config ------------------------------------------------------------------------------------------------------------
def test_config_derives_episode_length_and_checks_its_keys():
    from isaacgym_envs import compose
    from isaacgym_envs.utils.errors import ConfigError

    env = compose(["task=Anymal"]).task.env
    assert env.episodeLength == 2500 and env.controlFrequencyInv == 1  # 50 s at 50 Hz
    env = compose(["task=Anymal", "task.env.learn.episodeLength_s=20", "task.env.control.controlFrequencyInv=2"]).task
    assert (env.env.episodeLength, env.env.controlFrequencyInv) == (500, 2)
    assert compose(["task=Anymal", "task.env.episodeLength=40"]).task.env.episodeLength == 40
    assert compose(["task=Anymal", "task.sim.dt=0.01"]).task.env.episodeLength == 5000  # still 50 s
    for override, message in (
            ("task.env.defaultJointAngles.LF_KNEE=0.1", r"'task.env.defaultJointAngles.LF_KNEE' .*'LF_KFE'\?"),
            ("task.env.baseInitState.vLinear=[1.0,0.0,0.0]", r"vLinear=\[1.0, 0.0, 0.0\] is not supported"),
            ("task.env.randomCommandVelocityRanges.yaw=[1.0,-1.0]", r"yaw=\[1.0, -1.0\] is not allowed"),
            ("task.env.commands.fixed=[1.0,0.0]", r"fixed=\[1.0, 0.0\] is not allowed"),
            ("task.env.commands.standing_fraction=1.5", "standing_fraction=1.5 is not allowed"),
            ("task.env.commands.forward_fraction=-0.1", "forward_fraction=-0.1 is not allowed")):
        with pytest.raises(ConfigError, match=message):
            compose(["task=Anymal", override])
    with pytest.raises(ConfigError, match=r"episodeLength=40 and task.env.learn.episodeLength_s=20.0 \(1000 steps\) "
                                          r"disagree"):
        compose(["task=Anymal", "task.env.episodeLength=40", "task.env.learn.episodeLength_s=20"])
    from isaacgym_envs.tasks.anymal import AnymalEnvConfig, _default_joint_angles

    angles = _default_joint_angles()
    del angles["RH_KFE"]
    with pytest.raises(ConfigError, match=r"missing: \['RH_KFE'\], unknown: \[\]"):
        AnymalEnvConfig(defaultJointAngles=angles)


# -- train.py: ours and IsaacGymEnvs' files ----------------------------------------------------------------------------
def test_anymal_ppo_trains_at_a_small_num_envs():
    """cfg/train/AnymalPPO.yaml derives its minibatch (num_envs x 24 / 3), so 8 worlds train without an override."""
    proc = run_train("task=Anymal", "num_envs=8", "max_iterations=2")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "training finished: 2 epochs" in proc.stdout


def test_isaacgymenvs_anymal_files_train_unchanged(tmp_path):
    """IsaacGymEnvs' Anymal.yaml and AnymalPPO.yaml (tests/isaacgymenvs_1_5_1/) through train.py; the overrides only
    shrink the run (its minibatch of 32768 needs a multiple of 4096 worlds)."""
    cfg = tmp_path / "my_cfg"
    shutil.copytree(IGE_CFG, cfg)
    proc = run_train("task=IgeAnymal", "train=IgeAnymalPPO", "num_envs=8", "max_iterations=2",
                     "train.params.config.minibatch_size=64", flags=("-cd", str(cfg)))
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "training finished: 2 epochs" in proc.stdout
    task_file = str(cfg / "task" / "IgeAnymal.yaml")
    assert f"note: task.env.{{urdfAsset,viewer}} ({task_file}) are ignored here: IsaacGym's URDF import" in proc.stdout
    assert "dof_properties.stiffness" not in proc.stdout  # the servos' kp: randomized as actuator_gain when on


def test_shipped_policy_follows_resampled_commands():
    """assets/policies/Anymal.pth (docs/tasks.md#anymal: trained on MuJoCo Warp, 4096 envs on an H200) over a
    1000-step playback at 64 envs with each world's command drawn on its reset, on MuJoCo C (the default batch
    engine): mean |v_xy - command_xy| < 0.2 m/s and mean |yaw rate - command| < 0.3 rad/s (measured 0.090 / 0.101,
    4 falls). Fails if the model, the observation layout, the command sampler or the gains drift away from what it
    was trained on, or if the engines part."""
    figures, _ = play_shipped_policy("Anymal", "num_envs=64", "test_steps=1000", "physics=mujoco")
    assert figures["tracking/lin_vel_error"] < 0.2 and figures["tracking/yaw_rate_error"] < 0.3, figures
