"""Humanoid task: the reward function on hand-computed cases, the config, the observation layout, resets, and a short
CPU training run with playback. One compiled model per session (module-scoped fixture)."""

from __future__ import annotations

import dataclasses
import glob
import inspect
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from isaacgym_envs.config import merge_into_schema
from isaacgym_envs.rl.rlgames import build_rlgames_params
from isaacgym_envs.rl.rlgames_config import check_train_config
from isaacgym_envs.tasks.humanoid import (
    FALL_REWARD,
    REWARD_COMPONENTS,
    HumanoidTaskConfig,
    compute_locomotion_reward,
)
from isaacgym_envs.utils.errors import ConfigError

from conftest import make_task

REPO = Path(__file__).resolve().parent.parent
TASK_YAML = REPO / "cfg" / "task" / "Humanoid.yaml"
TRAIN_YAML = REPO / "cfg" / "train" / "HumanoidPPO.yaml"
NUM_ENVS = 8
KEYS = {"total_reward", *REWARD_COMPONENTS, "fallen", "done"}


def _batch(vel, ang, height, torques):
    """Float32 tensors (N, 3), (N, 3), (N,), (N, 21) from nested lists; torques rows are padded with zeros."""
    torque_rows = [row + [0.0] * (21 - len(row)) for row in torques]
    return (torch.tensor(vel), torch.tensor(ang), torch.tensor(height), torch.tensor(torque_rows))


def _close(actual: torch.Tensor, expected: list[float]) -> None:
    torch.testing.assert_close(actual, torch.tensor(expected), rtol=1e-6, atol=1e-6)


# -- compute_locomotion_reward --------------------------------------------------------------------------------------
def test_reward_on_target_with_default_weights():
    # vx on target, height on target: exp(0) = 1; torques 3, 4 -> 25 N^2m^2; |(0, 3, 4)| = 5 rad/s.
    out = compute_locomotion_reward(*_batch([[1.0, 0.7, -0.2]], [[0.0, 3.0, 4.0]], [0.9], [[3.0, 4.0]]))
    assert set(out) == KEYS
    _close(out["alive_bonus"], [2.0])
    _close(out["velocity_reward"], [1.5])
    _close(out["energy_penalty"], [-0.25])
    _close(out["height_reward"], [1.0])
    _close(out["angular_penalty"], [-0.5])
    _close(out["total_reward"], [2.0 + 1.5 - 0.25 + 1.0 - 0.5])
    assert out["fallen"].tolist() == [False] and out["done"].tolist() == [False]


def test_reward_off_target():
    # vx 0.5 (|err| 0.5 -> exp(-1)), height 1.0 (|err| 0.1 -> exp(-0.5)), 21 torques of 10 -> 2100, |w| = 2.
    out = compute_locomotion_reward(*_batch([[0.5, 0.0, 0.0]], [[2.0, 0.0, 0.0]], [1.0], [[10.0] * 21]))
    velocity, height = 1.5 * math.exp(-1.0), math.exp(-0.5)
    _close(out["velocity_reward"], [velocity])
    _close(out["energy_penalty"], [-21.0])
    _close(out["height_reward"], [height])
    _close(out["angular_penalty"], [-0.2])
    _close(out["total_reward"], [2.0 + velocity - 21.0 + height - 0.2])


def test_reward_fallen_env_is_minus_ten_with_zero_components():
    out = compute_locomotion_reward(*_batch([[1.0, 0.0, 0.0]], [[5.0, 5.0, 5.0]], [0.39], [[50.0] * 21]))
    _close(out["total_reward"], [FALL_REWARD])
    assert FALL_REWARD == -10.0
    for name in REWARD_COMPONENTS:
        _close(out[name], [0.0])
    assert out["fallen"].tolist() == [True] and out["done"].tolist() == [True]


def test_reward_mixed_batch_with_custom_weights():
    # Rows: on target; fallen; backwards at 1 m/s with a crouched torso; exactly at the fall threshold (not fallen).
    out = compute_locomotion_reward(
        *_batch(
            [[2.0, 0.0, 0.0], [2.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]],
            [0.8, 0.2, 0.6, 0.5],
            [[1.0], [1.0], [2.0, 2.0], []],
        ),
        target_velocity=2.0, target_height=0.8, alive_bonus=1.0, velocity_weight=2.0, energy_weight=0.5,
        height_weight=3.0, angular_penalty_weight=0.25, fall_threshold=0.5,
    )
    velocity_2 = 2.0 * math.exp(-2.0 * 3.0)
    height_2, height_3 = 3.0 * math.exp(-5.0 * 0.2), 3.0 * math.exp(-5.0 * 0.3)
    _close(out["alive_bonus"], [1.0, 0.0, 1.0, 1.0])
    _close(out["velocity_reward"], [2.0, 0.0, velocity_2, 2.0])
    _close(out["energy_penalty"], [-0.5, 0.0, -4.0, 0.0])
    _close(out["height_reward"], [3.0, 0.0, height_2, height_3])
    _close(out["angular_penalty"], [0.0, 0.0, -0.25, 0.0])
    _close(out["total_reward"], [1.0 + 2.0 - 0.5 + 3.0, -10.0, 1.0 + velocity_2 - 4.0 + height_2 - 0.25,
                                 1.0 + 2.0 + height_3])
    assert out["fallen"].tolist() == [False, True, False, False]
    assert out["done"].tolist() == [False, True, False, False]


# -- config ---------------------------------------------------------------------------------------------------------
def _task_config(**env_overrides) -> HumanoidTaskConfig:
    values = OmegaConf.merge(OmegaConf.load(TASK_YAML), {"env": env_overrides})
    return merge_into_schema(HumanoidTaskConfig, values, "task", str(TASK_YAML))


def test_task_yaml_matches_schema_defaults_and_issue():
    cfg = _task_config()
    assert cfg == HumanoidTaskConfig()
    assert cfg.sim.dt == pytest.approx(1.0 / 60.0, rel=1e-12)
    assert (cfg.sim.substeps, cfg.env.episodeLength, cfg.env.numActions) == (2, 1000, 21)
    keywords = [name for name, p in inspect.signature(compute_locomotion_reward).parameters.items()
                if p.default is not inspect.Parameter.empty]
    assert [f.name for f in dataclasses.fields(cfg.env.reward)] == keywords


def test_task_config_rejects_bad_values():
    with pytest.raises(ConfigError, match="energy_weight"):
        _task_config(reward={"energy_weight": -1.0})
    with pytest.raises(ConfigError, match="Did you mean 'alive_bonus'"):
        _task_config(reward={"alive_bonu": 1.0})
    with pytest.raises(ConfigError, match="startHeight"):
        _task_config(startHeight=0.3)


def test_train_yaml_sizes_at_4096_envs():
    train = OmegaConf.load(TRAIN_YAML)
    composed = OmegaConf.create({"seed": 42, "train": train})  # the YAML's params.seed is ${...seed}
    check_train_config(OmegaConf.to_container(composed, resolve=True)["train"], "Humanoid")
    train_dict = OmegaConf.to_container(train, resolve=False)
    params = build_rlgames_params(train_dict, task_name="Humanoid", num_envs=4096, rl_device="cuda:0", seed=0,
                                  run_dir="/tmp/runs/x", max_epochs=None, multi_gpu=False)["params"]
    config = params["config"]
    assert params["network"]["mlp"]["units"] == [400, 200, 100]
    assert (config["horizon_length"], config["mini_epochs"], config["minibatch_size"]) == (32, 5, 32768)
    assert (config["learning_rate"], config["kl_threshold"], config["max_epochs"]) == (5e-4, 0.008, 1000)


# -- the task on Warp's CPU device ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def task():
    # A non-default alive bonus checks that the reward's weights come from the config.
    env = make_task("Humanoid", NUM_ENVS, "task.env.reward.alive_bonus=3.0")
    yield env
    env.close()


def test_model(task):
    m = task.mj_model
    hinges = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    assert (m.nbody, m.nu, len(hinges)) == (13, 21, 21)  # 12 bodies and the world
    assert m.jnt_type[task._joint_id("root")] == mujoco.mjtJoint.mjJNT_FREE
    assert task.actuated_joint_names() == task.joint_names
    assert (m.actuator_gaintype == mujoco.mjtGain.mjGAIN_FIXED).all() and (m.actuator_biastype == 0).all()
    assert m.opt.solver == mujoco.mjtSolver.mjSOL_NEWTON
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.timestep == pytest.approx(1.0 / 120.0)


def test_observation_layout_names_simulator_quantities(task):
    assert task.num_obs == 76
    assert [name for name, _ in task.obs_layout] == [
        "joint_pos", "joint_vel", "root_quat_w", "root_ang_vel_b", "root_lin_vel_b", "gravity_b", "prev_actions"]
    task.reset()
    gen = torch.Generator().manual_seed(1)
    for _ in range(5):
        task.step(torch.rand(NUM_ENVS, 21, generator=gen) * 2.0 - 1.0)
    # A non-trivial state: tilted torsos, bent joints, every velocity non-zero.
    qpos, qvel = task.sim.qpos, task.sim.qvel
    quat = torch.randn(NUM_ENVS, 4, generator=gen)
    qpos[:, 3:7] = quat / quat.norm(dim=-1, keepdim=True)
    qpos[:, 7:] = torch.clamp(torch.randn(NUM_ENVS, 21, generator=gen), task.robot.dof_lower, task.robot.dof_upper)
    qvel[:] = torch.randn(NUM_ENVS, 27, generator=gen) * 2.0
    actions = torch.rand(NUM_ENVS, 21, generator=gen) * 2.0 - 1.0
    task.actions = actions.clone()
    task.compute_observations()

    q, v = qpos.double().numpy(), qvel.double().numpy()
    rot = np.zeros((NUM_ENVS, 9))
    for i in range(NUM_ENVS):
        mujoco.mju_quat2Mat(rot[i], q[i, 3:7])
    rot = rot.reshape(NUM_ENVS, 3, 3)  # body -> world
    expected = {
        "joint_pos": q[:, 7:28],
        "joint_vel": v[:, 6:27],
        "root_quat_w": q[:, 3:7],
        "root_ang_vel_b": v[:, 3:6],  # MuJoCo's free joint: angular velocity in the body frame
        "root_lin_vel_b": np.einsum("nji,nj->ni", rot, v[:, 0:3]),  # world-frame qvel[0:3] rotated into the body
        "gravity_b": np.einsum("nji,j->ni", rot, np.array([0.0, 0.0, -1.0])),
        "prev_actions": actions.double().numpy(),
    }
    obs = task.obs_buf.double().numpy()
    for name, value in expected.items():
        np.testing.assert_allclose(obs[:, task.obs_slices[name]], value, atol=2e-5, err_msg=name)


def test_step_reward_uses_applied_torques_and_config_weights(task):
    task.reset()
    task.pop_log_scalars()  # start this test's epoch of logged scalars
    actions = torch.linspace(-1.5, 1.5, NUM_ENVS * 21).reshape(NUM_ENVS, 21)  # some beyond the clip range
    _, rew, done, extras = task.step(actions)
    applied = torch.clamp(actions, -1.0, 1.0) * torch.tensor(task.mj_model.actuator_gear[:, 0], dtype=torch.float32)
    torch.testing.assert_close(task.joint_torques(), applied)
    robot = task.robot
    out = compute_locomotion_reward(robot.root_lin_vel_w, robot.root_ang_vel_b, robot.root_pos_w[:, 2], applied,
                                    **dataclasses.asdict(task.cfg.env.reward))
    torch.testing.assert_close(rew, out["total_reward"])
    assert not done.any() and not extras["time_outs"].any()
    assert set(task.reward_terms) == {*REWARD_COMPONENTS, "fall"}
    torch.testing.assert_close(task.reward_terms["alive_bonus"], torch.full((NUM_ENVS,), 3.0))
    torch.testing.assert_close(torch.stack(list(task.reward_terms.values())).sum(0), rew)
    logged = task.pop_log_scalars()
    vx_error = (task.robot.root_lin_vel_w[:, 0] - task.cfg.env.reward.target_velocity).abs().mean()  # nobody fell
    assert logged["tracking/vx_abs_error"] == pytest.approx(float(vx_error), rel=1e-5)
    logged_terms = {key for key in logged if key.startswith("reward_terms/")}
    assert logged_terms == {f"reward_terms/{name}" for name in task.reward_terms}
    assert logged["health/nonfinite_worlds"] == 0 and logged["health/overflow_worlds"] == 0


def test_reset_pose_noise_and_zero_action_standing(task):
    task.reset()
    cfg = task.cfg.env
    torch.testing.assert_close(task.robot.root_pos_w, torch.tensor([0.0, 0.0, cfg.startHeight]).expand(NUM_ENVS, 3))
    torch.testing.assert_close(task.robot.root_quat_w, torch.tensor([1.0, 0.0, 0.0, 0.0]).expand(NUM_ENVS, 4))
    assert (task.robot.dof_pos.abs() <= cfg.resetPositionNoise + 1e-6).all() and task.robot.dof_pos.abs().sum() > 0
    assert (task.robot.dof_pos >= task.robot.dof_lower).all() and (task.robot.dof_pos <= task.robot.dof_upper).all()
    assert (task.robot.dof_vel.abs() <= cfg.resetVelocityNoise + 1e-6).all() and task.robot.dof_vel.abs().sum() > 0
    for _ in range(20):  # a third of a second with zero torques: still standing
        _, _, done, _ = task.step(torch.zeros(NUM_ENVS, 21))
        assert not done.any()
    assert (task.robot.root_pos_w[:, 2] > 0.85).all()


def _lay_down(task, env: int) -> None:
    """Put env's humanoid on its back 0.3 m up: below the 0.4 m fall threshold, nothing touching the floor."""
    task.sim.qpos[env, 2] = 0.3
    task.sim.qpos[env, 3:7] = torch.tensor([math.cos(math.pi / 4), 0.0, -math.sin(math.pi / 4), 0.0])


def test_fall_and_timeout_reset_only_their_envs(task):
    task.reset()
    task.step(torch.zeros(NUM_ENVS, 21))
    _lay_down(task, 0)
    task.progress_buf[1] = task.max_episode_length - 1  # env 1 times out
    _, rew, done, extras = task.step(torch.ones(NUM_ENVS, 21))
    assert done.tolist() == [True, True] + [False] * (NUM_ENVS - 2)
    assert extras["time_outs"].tolist() == [False, True] + [False] * (NUM_ENVS - 2)
    assert rew[0].item() == FALL_REWARD and rew[1].item() > 0.0
    assert task.progress_buf.tolist() == [0, 0] + [2] * (NUM_ENVS - 2)
    assert task.robot.root_pos_w[:2, 2].tolist() == pytest.approx([task.cfg.env.startHeight] * 2)
    assert (task.obs_buf[:2, task.obs_slices["prev_actions"]] == 0).all()
    assert (task.obs_buf[2:, task.obs_slices["prev_actions"]] == 1).all()


def test_step_makes_no_host_sync(task):
    from test_no_host_sync import host_syncs_forbidden  # the shared guard (tests/ is on sys.path under pytest)

    task.reset()
    task.step(torch.zeros(NUM_ENVS, 21))
    _lay_down(task, 0)  # a fall and a time-out inside the guarded steps
    task.progress_buf[1] = task.max_episode_length - 1
    actions = torch.rand(NUM_ENVS, 21, generator=torch.Generator().manual_seed(2)) * 2.0 - 1.0
    with host_syncs_forbidden():
        for _ in range(3):
            task.step(actions)
    assert task.progress_buf[:2].tolist() == [2, 2]


# -- a short training run and its playback (subprocesses, as a user runs them) ---------------------------------------
def _train_py(*overrides: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.run([sys.executable, str(REPO / "train.py"), "task=Humanoid", "headless=True", "sim_device=cpu",
                           "rl_device=cpu", *overrides], cwd=REPO, env=env, capture_output=True, text=True,
                          timeout=600)


@pytest.fixture(scope="module")
def trained_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("humanoid") / "run"
    result = _train_py("num_envs=16", "max_iterations=2", "train.params.config.save_best_after=1", "verbose=True",
                       f"hydra.run.dir={run_dir}")
    return run_dir, result


def test_short_cpu_training_run(trained_run):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    run_dir, result = trained_run
    output = result.stdout + result.stderr
    assert result.returncode == 0, output[-4000:]
    assert "fps step" in output and not re.search(r"\bnan\b", output, re.IGNORECASE)  # verbose: rl_games' lines
    assert glob.glob(str(run_dir / "nn" / "*.pth"))
    events = EventAccumulator(str(run_dir / "summaries"))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    assert {f"reward_terms/{name}" for name in (*REWARD_COMPONENTS, "fall")} <= tags
    for tag in tags:
        assert all(math.isfinite(event.value) for event in events.Scalars(tag)), tag


def test_playback_of_the_checkpoint(trained_run, tmp_path):
    run_dir, result = trained_run
    assert result.returncode == 0
    checkpoint = sorted(glob.glob(str(run_dir / "nn" / "*.pth")))[-1]
    played = _train_py("test=True", f"checkpoint={checkpoint}", "num_envs=4", "test_steps=50",
                       f"hydra.run.dir={tmp_path / 'play'}")
    assert played.returncode == 0, (played.stdout + played.stderr)[-4000:]
    assert "playback:" in played.stdout


def test_shipped_policy_walks_at_the_target_speed(tmp_path):
    """assets/policies/Humanoid.pth (trained on an H100 with cfg/task/Humanoid.yaml) still walks on the CPU: no
    falls in 300 steps and |vx - 1 m/s| well under the 0.25 m/s of issue #3. Fails if the model, the observation
    layout or the reward weights drift away from what the policy was trained on."""
    played = _train_py("test=True", f"checkpoint={REPO / 'assets' / 'policies' / 'Humanoid.pth'}", "num_envs=8",
                       "test_steps=300", f"hydra.run.dir={tmp_path / 'play'}")
    assert played.returncode == 0, (played.stdout + played.stderr)[-4000:]
    line = next(line for line in played.stdout.splitlines() if line.startswith("playback:"))
    # No episode ends in 300 steps (a fall would end one early), so playback reports the running returns.
    match = re.search(r"(\d+) episodes finished.*running reward [\d.]+ over ([\d.]+) steps.*"
                      r"tracking/vx_abs_error ([\d.]+)", line)
    assert match, line
    episodes, length, vx_error = int(match[1]), float(match[2]), float(match[3])
    assert episodes == 0 and length == 300.0, line  # nobody fell
    assert vx_error < 0.1, line
