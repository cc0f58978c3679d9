"""Blow-up guard: non-finite or overflowed worlds are reset on the device, counted, and never reach training."""

from __future__ import annotations

import math

import pytest
import torch

from isaacgym_envs.tasks.base.vec_task import SimulationUnstable


def test_nan_in_chosen_worlds_resets_exactly_those(ant):
    ant.reset()
    ant.health.max_unstable_fraction = 1.0
    try:
        for _ in range(3):
            ant.step(torch.zeros(ant.num_envs, 8))
        ant.pop_log_scalars()
        ant.robot.root_lin_vel_w[[1, 6], 0] = float("nan")
        obs, rew, done, extras = ant.step(torch.zeros(ant.num_envs, 8))
        expected = torch.zeros(ant.num_envs, dtype=torch.bool)
        expected[[1, 6]] = True
        assert torch.equal(done, expected)
        assert torch.equal(extras["time_outs"], expected)  # a blow-up is a truncation, not the policy's failure
        assert torch.isfinite(obs["obs"]).all() and torch.isfinite(rew).all()
        assert torch.isfinite(ant.sim.qvel).all()
        assert (ant.progress_buf[expected] == 0).all() and (ant.progress_buf[~expected] == 4).all()
        assert ant.pop_log_scalars()["health/nonfinite_worlds"] == 2.0
    finally:
        ant.health.max_unstable_fraction = ant.cfg.sim.max_unstable_fraction


def test_too_many_blow_ups_stop_with_a_message_naming_the_knob(ant):
    ant.reset()
    ant.pop_log_scalars()
    ant.robot.root_lin_vel_w[:, 0] = float("nan")
    ant.step(torch.zeros(ant.num_envs, 8))
    with pytest.raises(SimulationUnstable, match=r"^Ant: non-finite state.*task.sim.max_unstable_fraction=0.01.*"
                                                 r"task.sim.dt"):
        ant.pop_log_scalars()


def test_training_with_periodic_nan_injection_completes(tmp_path, monkeypatch):
    from isaacgym_envs import compose
    from isaacgym_envs.launch import run
    from isaacgym_envs.tasks.cartpole import Cartpole

    from test_train import scalars

    original = Cartpole.pre_physics_step
    calls = {"n": 0}

    def pre_physics_step_with_nan(self, actions):
        original(self, actions)
        calls["n"] += 1
        if calls["n"] % 7 == 0:  # every 7th step, poison one world's velocity
            self.sim.qvel[calls["n"] % self.num_envs, 1] = float("nan")

    monkeypatch.setattr(Cartpole, "pre_physics_step", pre_physics_step_with_nan)
    config = compose(["task=Cartpole", "num_envs=32", "max_iterations=4", "sim_device=cpu", "rl_device=cpu",
                      "headless=True", "train.params.config.save_best_after=1"])
    result = run(config, str(tmp_path / "run"))
    injected = sum(row["health/nonfinite_worlds"] for row in result.history)
    assert injected == calls["n"] // 7 > 0
    logged = scalars(str(tmp_path / "run"))
    for tag in ("losses/a_loss", "losses/c_loss", "reward_terms/alive"):
        assert all(math.isfinite(v) for v in logged[tag]), tag


def test_a_world_diverging_on_mujoco_warp_is_reset_and_counted_though_its_state_stays_finite():
    """MuJoCo Warp flags |qacc| > 1e10 (BADQACC) but leaves the world's state finite and huge; MuJoCo C would have
    reset it. The guard must end that world's episode as a truncation, not let its speeds reach rewards."""
    from conftest import make_task

    task = make_task("Cartpole", 4, "physics=warp")
    try:
        task.reset()
        task.pop_log_scalars()
        task.health.max_unstable_fraction = 1.0
        task.sim.qvel[2, 1] = 1e8  # rad/s on the pole: the step's accelerations pass 1e10
        obs, rew, done, extras = task.step(torch.zeros(4, 1))
        expected = torch.tensor([False, False, True, False])
        assert torch.equal(done, expected) and torch.equal(extras["time_outs"], expected)
        assert rew[2] == 0.0 and task.sim.qvel.abs().max() < 10.0
        assert task.pop_log_scalars()["health/nonfinite_worlds"] == 1.0
        task.step(torch.zeros(4, 1))
        assert task.pop_log_scalars()["health/nonfinite_worlds"] == 0.0  # the reset cleared the engine's flag
    finally:
        task.close()


def test_a_world_faster_than_max_qvel_is_reset_though_finite(ant):
    ant.reset()
    ant.health.max_unstable_fraction = 1.0
    try:
        ant.step(torch.zeros(ant.num_envs, 8))
        ant.pop_log_scalars()
        ant.sim.qvel[3, 0] = 10.0 * ant.cfg.sim.max_qvel  # the torso launched along x (finite, meaningless)
        obs, rew, done, extras = ant.step(torch.zeros(ant.num_envs, 8))
        assert done[3] and extras["time_outs"][3] and done.sum() == 1 and rew[3] == 0.0
        assert ant.sim.qvel.abs().max() < ant.cfg.sim.max_qvel
        assert ant.pop_log_scalars()["health/nonfinite_worlds"] == 1.0
    finally:
        ant.health.max_unstable_fraction = ant.cfg.sim.max_unstable_fraction


def test_max_qvel_must_be_positive():
    from isaacgym_envs.config.sim import SimConfig
    from isaacgym_envs.utils.errors import ConfigError

    with pytest.raises(ConfigError, match="max_qvel"):
        SimConfig(max_qvel=0.0)
