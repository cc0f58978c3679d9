"""Policy export: ONNX and TorchScript actors with the observation normalizer folded in, plus their JSON."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from conftest import ROOT, run_train


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """A 2-epoch Cartpole checkpoint and its export via the command line; (checkpoint, export dir, process)."""
    root = tmp_path_factory.mktemp("export")
    proc = run_train("task=Cartpole", "num_envs=16", "max_iterations=2", "train.params.config.save_best_after=1",
                     f"hydra.run.dir={root / 'run'}", timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    checkpoint = root / "run" / "nn" / "Cartpole.pth"
    out = root / "exported"
    proc = subprocess.run([sys.executable, "-m", "isaacgym_envs.export", f"checkpoint={checkpoint}",
                           f"export_dir={out}"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    return checkpoint, out, proc


@pytest.fixture(scope="module")
def player(exported):
    """rl_games' own player restored from the checkpoint: the reference policy."""
    from isaacgym_envs.export import build_player, load_config

    checkpoint = str(exported[0])
    return build_player(checkpoint, load_config(checkpoint, [], "Cartpole"), 4, 1)


def random_obs(batch: int, seed: int, n: int = 4) -> torch.Tensor:
    return torch.randn(batch, n, generator=torch.Generator().manual_seed(seed)) * 2.0


def test_export_writes_onnx_torchscript_and_json(exported):
    _, out, proc = exported
    assert (out / "Cartpole.onnx").stat().st_size > 0 and (out / "Cartpole.pt").stat().st_size > 0
    meta = json.loads((out / "Cartpole.json").read_text())
    assert meta["task"] == "Cartpole" and meta["num_obs"] == 4 and meta["num_actions"] == 1
    assert meta["observation_names"] == ["cart_pos", "cart_vel", "pole_angle", "pole_vel"]  # Cartpole.obs_layout
    assert meta["inputs"] == {"obs": ["batch", 4]} and meta["outputs"] == {"actions": ["batch", 1]}
    assert meta["normalization"] == "folded in" and meta["files"] == {"onnx": "Cartpole.onnx",
                                                                      "torchscript": "Cartpole.pt"}
    assert "max |action difference|" in proc.stdout
    # every task: its observation's named slices and the noise and latency it was trained with (none here); only
    # tasks that declare a controller recipe (Anymal, AnymalTerrain: tests/test_sim2sim.py) have `deployment`
    assert meta["observation_slices"] == {"cart_pos": [0, 1], "cart_vel": [1, 2], "pole_angle": [2, 3],
                                          "pole_vel": [3, 4]}
    assert meta["training_noise"] == {"observation_uniform_halfwidth": [0.0] * 4, "observation_gaussian_std": [0.0] * 4,
                                      "action_latency_steps": 0, "action_noise_std": 0.0}
    assert "deployment" not in meta and meta["training_physics"] == "auto"


@pytest.mark.parametrize("batch", [1, 64])
def test_onnx_matches_the_torch_policy(exported, player, batch):
    import onnxruntime

    _, out, _ = exported
    obs = random_obs(batch, seed=batch)
    expected = player.get_action(obs.clone(), is_deterministic=True).numpy()
    session = onnxruntime.InferenceSession(str(out / "Cartpole.onnx"), providers=["CPUExecutionProvider"])
    actual = session.run(["actions"], {"obs": obs.numpy()})[0]
    assert actual.shape == (batch, 1)
    np.testing.assert_allclose(actual, expected, rtol=0, atol=1e-5)


def test_torchscript_matches_the_torch_policy(exported, player):
    _, out, _ = exported
    obs = random_obs(32, seed=7)
    expected = player.get_action(obs.clone(), is_deterministic=True)
    actual = torch.jit.load(str(out / "Cartpole.pt"))(obs)
    torch.testing.assert_close(actual, expected, rtol=0, atol=1e-6)


def test_normalizer_is_folded_in(exported, player):
    """The exported actor takes raw observations: the checkpoint's running mean/var are inside it."""
    from isaacgym_envs.export import DeterministicActor

    state = torch.load(exported[0], weights_only=False)
    mean = state["model"]["running_mean_std.running_mean"]
    var = state["model"]["running_mean_std.running_var"]
    assert not torch.allclose(var, torch.ones_like(var))  # two epochs of statistics, not the identity
    actor = DeterministicActor(player.model)
    torch.testing.assert_close(actor.obs_mean, mean.float())
    torch.testing.assert_close(actor.obs_std, torch.sqrt(var.float() + 1e-5))
    # Without the normalizer the same network gives other actions: folding matters.
    obs = random_obs(16, seed=3)
    raw = torch.clamp(player.model.a2c_network({"obs": obs, "rnn_states": None})[0], -1, 1)
    assert not torch.allclose(raw, actor(obs))


def test_observation_names_come_from_the_task_layout():
    from isaacgym_envs.export import action_names, observation_names
    from isaacgym_envs.tasks import task_class

    humanoid = task_class("Humanoid")
    names = observation_names(humanoid, humanoid.num_obs)
    assert len(names) == 76 and names[0] == "joint_pos[0]" and names[-1] == "prev_actions[20]"
    assert action_names(humanoid, 21)[0] == "abdomen_z"
    ant = task_class("Ant")
    assert ant.num_obs == 60 and observation_names(ant, 60)[12:14] == ["dof_pos_scaled[0]", "dof_pos_scaled[1]"]
    assert observation_names(task_class("Cartpole"), 5) == [f"obs[{i}]" for i in range(5)]  # sizes disagree


def test_export_of_a_missing_checkpoint_is_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "isaacgym_envs.export", f"checkpoint={tmp_path / 'none.pth'}"],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [f"error: checkpoint={str(tmp_path / 'none.pth')!r} not found"]


def test_an_unclipped_policy_exports_unclipped(tmp_path):
    """Go1 trains with rl_games' clip_actions false (cfg/train/Go1PPO.yaml): the exported actor must not clamp to
    +-1 either, or the deployed robot gets other actions than training gave it (before the fix: 5.65 apart, and the
    sim-to-sim robot fell at 1 m/s)."""
    from isaacgym_envs.export import export_policy, onnx_actions

    result = export_policy(str(ROOT / "assets" / "policies" / "Go1.pth"), export_dir=str(tmp_path))
    assert result.max_abs_diff_torchscript < 1e-5 and result.max_abs_diff_onnx < 1e-4
    meta = json.loads(Path(result.json_path).read_text())
    assert meta["action_range"] == [-100.0, 100.0] and meta["deployment"]["action_clip"] == 100.0
    actions = onnx_actions(result.onnx_path, random_obs(256, seed=1, n=meta["num_obs"]).numpy())
    assert np.abs(actions).max() > 1.0
