"""Our PPO rollout (`A2CAgent.play_steps`) against rl_games 1.6.5's: the same training, with no host sync per
step. Cartpole on the CPU, where training is deterministic for a seed."""

from __future__ import annotations

import torch
from rl_games.algos_torch import a2c_continuous
from rl_games.common import a2c_common

from isaacgym_envs import compose
from isaacgym_envs.launch import run
from isaacgym_envs.rl.rlgames import A2CAgent

from test_no_host_sync import host_syncs_forbidden
from test_train import scalars

# Short episodes, so that many end inside every rollout (and some rollouts see none end in a given step).
OVERRIDES = ["task=Cartpole", "num_envs=16", "max_iterations=6", "sim_device=cpu", "rl_device=cpu", "headless=True",
             "task.env.episodeLength=40", "train.params.config.save_best_after=1"]


def _train(run_dir: str, *overrides: str):
    return run(compose([*OVERRIDES, *overrides]), run_dir)


def test_rollout_trains_exactly_like_rl_games(tmp_path, monkeypatch):
    ours = _train(str(tmp_path / "ours"))
    played = []
    monkeypatch.setattr(a2c_continuous.A2CAgent, "play_steps",
                        lambda self: played.append(1) or a2c_common.A2CBase.play_steps(self))
    original = _train(str(tmp_path / "original"), "train.params.config.sync_free_rollout=false")
    assert len(played) == 6  # the switch gave rl_games' own rollout, once per epoch
    keys = ("episode/reward_mean", "episode/length_mean")
    assert all(key in row for row in ours.history for key in keys)  # episodes ended in every epoch
    for mine, theirs in zip(ours.history, original.history, strict=True):
        for key in (*keys, "reward_terms/alive"):
            assert mine[key] == theirs[key], (key, mine["epoch"])
    logged, reference = scalars(str(tmp_path / "ours")), scalars(str(tmp_path / "original"))
    for tag in ("losses/a_loss", "losses/c_loss", "rewards/step", "episode_lengths/step"):
        assert logged[tag] == reference[tag], tag


def test_rollout_steps_make_no_host_sync(tmp_path, monkeypatch):
    """Everything in `play_steps` but the once-per-rollout episode bookkeeping runs with host syncs forbidden."""
    calls = []
    real_play_steps, real_update = A2CAgent.play_steps, A2CAgent._update_episode_means

    def deferred_update(self, record):
        calls.append([t.clone() for t in record])

    def guarded_play_steps(self):
        with monkeypatch.context() as patch:
            patch.setattr(A2CAgent, "_update_episode_means", deferred_update)
            with host_syncs_forbidden():
                batch = real_play_steps(self)
        real_update(self, calls[-1])
        return batch

    monkeypatch.setattr(A2CAgent, "play_steps", guarded_play_steps)
    result = _train(str(tmp_path / "guarded"))
    assert len(calls) == 6
    assert any(bool(record[0].any()) for record in calls)  # episodes ended, and were recorded
    assert 0 < result.history[-1]["episode/length_mean"] <= 40  # the meters were fed after the guard


def test_falls_back_to_rl_games_for_observers_that_read_process_infos(tmp_path, monkeypatch):
    from isaacgym_envs.rl.rlgames import TaskObserver

    seen = []
    monkeypatch.setattr(TaskObserver, "process_infos", lambda self, infos, done_indices: seen.append(done_indices))
    _train(str(tmp_path / "fallback"))
    assert seen and all(isinstance(d, torch.Tensor) for d in seen)
    assert sum(len(d) for d in seen) > 0
