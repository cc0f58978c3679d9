"""Cartpole trains and plays back on the CPU through rl_games' SAC, rsl_rl and skrl 2, each through its own library;
skrl 1.4's IsaacGymEnvs wrapper drives our VecTask unchanged; their configs are checked like rl_games PPO's."""

from __future__ import annotations

import glob
import json
import os
import subprocess
import sys

import pytest
import torch

from isaacgym_envs import launch
from isaacgym_envs.api import compose_config
from isaacgym_envs.config import validate_config
from isaacgym_envs.rl import libraries
from isaacgym_envs.utils.errors import ConfigError

from conftest import ROOT

# Uniformly random forces score 2.7 per episode on Cartpole (episodes of 14 steps) and no force at all 44 (68 steps,
# measured over 1000 steps x 256 envs): 100 takes a policy that balances the pole on purpose.
LEARNED_REWARD = 100.0
SKRL14_DIR = os.environ.get("ISAACGYM_ENVS_SKRL14", str(ROOT / "build" / "skrl14"))


def run(*overrides: str) -> subprocess.CompletedProcess:
    """`python train.py` on the CPU with one torch thread (several on a busy 2-core machine slow skrl's updates 10x)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1", OMP_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, "train.py", "sim_device=cpu", "rl_device=cpu", "headless=True",
                           "task=Cartpole", *overrides], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    return proc


def rewards(run_dir) -> list[float]:
    with open(os.path.join(run_dir, "metrics.jsonl")) as f:
        return [json.loads(line)["episode/reward_mean"] for line in f]


@pytest.mark.parametrize("train, iterations, checkpoint", [
    ("CartpoleSAC", 200, "nn/Cartpole.pth"),
    ("CartpoleRslRl", 40, "model_39.pt"),
    ("CartpoleSkrl", 50, "checkpoints/best_agent.pt"),
])
def test_cartpole_learns_and_plays_back(tmp_path, train, iterations, checkpoint):
    """Train with the README command; play the checkpoint back through the same `launch.run` in this process (a
    second `train.py test=True` process would add ~5 s of start-up to each case)."""
    run_dir = tmp_path / "train"
    threads = ["+train.params.torch_threads=1"] if train == "CartpoleSAC" else []  # rl_games sets its own count
    run(f"train={train}", "num_envs=64", f"max_iterations={iterations}", *threads, f"hydra.run.dir={run_dir}")
    curve = rewards(run_dir)
    assert len(curve) == iterations and max(curve) >= LEARNED_REWARD, curve
    assert (run_dir / "config.yaml").exists() and (run_dir / "metrics.csv").exists()
    assert glob.glob(str(run_dir / "**" / "events.out.tfevents.*"), recursive=True)
    path = run_dir / checkpoint
    state = torch.load(path, weights_only=False)
    info = state.get("task_info") or state.get("infos")
    assert (info["name"], info["num_obs"], info["num_actions"]) == ("Cartpole", 4, 1)
    config = validate_config(compose_cfg("task=Cartpole", f"train={train}", "test=True", f"checkpoint={path}",
                                         "num_envs=16", "test_steps=600", "sim_device=cpu", "rl_device=cpu"))
    result = launch.run(config, str(tmp_path / "play"))
    assert result.episodes > 0 and result.mean_reward >= LEARNED_REWARD, result
    if train == "CartpoleSAC":  # resume as PPO does: epochs and frames go on, into a new run dir
        (last,) = glob.glob(str(run_dir / "nn" / f"last_Cartpole_ep_{iterations}_rew_*.pth"))
        config = validate_config(compose_cfg("task=Cartpole", f"train={train}", f"checkpoint={last}", "num_envs=64",
                                             f"max_iterations={iterations + 2}", "sim_device=cpu", "rl_device=cpu",
                                             "+train.params.torch_threads=1"))
        resumed = launch.run(config, str(tmp_path / "resumed"))
        assert [row["epoch"] for row in resumed.history] == [iterations + 1, iterations + 2]
        assert resumed.history[0]["frame"] == (iterations + 1) * 64 * 8
        assert glob.glob(str(tmp_path / "resumed" / "nn" / f"last_Cartpole_ep_{iterations + 2}_rew_*.pth"))


def test_rsl_rl_resume_puts_the_worlds_back_on_the_checkpoints_terrain_levels(tmp_path, capsys):
    """rsl_rl's checkpoint `infos` carry the task's env state, as rl_games' `env_state` does: a resumed run starts
    every world on its saved terrain level, not at level 0."""
    rough = ["task.terrain.type=rough", "task.terrain.levels=3", "task.terrain.tiles=2",
             "task.terrain.tile_size=[4.0,4.0]", "task.terrain.max_height=0.1", "task.terrain.border=0.5"]
    base = ["task=Ant", "train=AntRslRl", "num_envs=8", "sim_device=cpu", "rl_device=cpu", "physics=mujoco", *rough]
    launch.run(validate_config(compose_cfg(*base, "max_iterations=1")), str(tmp_path / "train"))
    (path,) = glob.glob(str(tmp_path / "train" / "model_*.pt"))
    state = torch.load(path, weights_only=False)
    assert state["infos"]["env_state"]["terrain"]["level"].shape == (8,)
    state["infos"]["env_state"]["terrain"]["level"].fill_(2)  # as if the curriculum had got there
    torch.save(state, path)
    capsys.readouterr()
    launch.run(validate_config(compose_cfg(*base, f"checkpoint={path}", "max_iterations=2")), str(tmp_path / "resumed"))
    out = capsys.readouterr().out
    assert "resumed the terrain curriculum from the checkpoint: level mean 2.00 over 8 worlds" in out


def test_skrl14_isaacgym_wrapper_drives_the_vectask_unchanged():
    if not os.path.isdir(os.path.join(SKRL14_DIR, "skrl")):
        pytest.fail(f"skrl 1.4 is not at {SKRL14_DIR}: pip install --no-deps --target {SKRL14_DIR} 'skrl==1.4.*' "
                    f"(.ci/run does this)")
    env = dict(os.environ, PYTHONPATH=SKRL14_DIR, OMP_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, str(ROOT / "tests" / "skrl14_contract.py")], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "contract ok: skrl 1.4." in proc.stdout


def compose_cfg(*overrides: str):
    return compose_config(list(overrides))


@pytest.mark.parametrize("overrides, message", [
    (["train=CartpoleSAC", "+train.params.config.batch_sise=64"],
     "Unknown config key 'train.params.config.batch_sise' (cfg/train/CartpoleSAC.yaml). Did you mean 'batch_size'?"),
    (["train=CartpoleSAC", "train.params.config.batch_size=0"],
     "train.params.config.batch_size=0 is not allowed: it must be a number > 0"),
    (["train=CartpoleSAC", "~train.params.config.actor_lr"],
     "train.params.config.actor_lr is missing (cfg/train/CartpoleSAC.yaml); rl_games' SAC needs it"),
    (["train=CartpoleRslRl", "+train.runner.algorithm.learning_rat=1e-3"],
     "Unknown config key 'train.runner.algorithm.learning_rat' (cfg/train/CartpoleRslRl.yaml); allowed: "),
    (["train=CartpoleRslRl", "+train.runner.actor.hidden_dim=[8]"],
     "Unknown config key 'train.runner.actor.hidden_dim' (cfg/train/CartpoleRslRl.yaml); allowed: "),
    (["train=CartpoleRslRl", "train.runner.num_steps_per_env=0"],
     "train.runner.num_steps_per_env=0 is not allowed: it must be an integer > 0"),
    (["train=CartpoleSkrl", "+train.runner.agent.rollout=8"],
     "Unknown config key 'train.runner.agent.rollout' (cfg/train/CartpoleSkrl.yaml); allowed: "),
    (["train=CartpoleSkrl", "train.library=sb3"],
     "train.library='sb3' is not allowed; allowed: rl_games, rsl_rl, skrl"),
])
def test_bad_library_configs_give_one_line_errors(overrides, message):
    with pytest.raises(ConfigError) as info:
        validate_config(compose_cfg(*overrides))
    assert str(info.value).startswith(message) and "\n" not in str(info.value)


def test_every_library_config_validates():
    for task, train in (("Cartpole", "CartpoleSAC"), ("Ant", "AntSAC"), ("Humanoid", "HumanoidSAC"),
                        ("Cartpole", "CartpoleRslRl"), ("Ant", "AntRslRl"), ("Cartpole", "CartpoleSkrl"),
                        ("Ant", "AntSkrl")):
        assert validate_config(compose_cfg(f"task={task}", f"train={train}")).task.name == task


def test_missing_library_names_the_pip_command(monkeypatch):
    monkeypatch.setitem(sys.modules, "rsl_rl", None)  # import rsl_rl now raises ImportError
    with pytest.raises(ConfigError) as info:
        libraries.require("rsl_rl")
    assert str(info.value) == "train.library=rsl_rl needs the rsl_rl package: pip install -e '.[rslrl]'"


def test_library_benchmark_without_the_library_stops_before_any_run(monkeypatch, tmp_path):
    from benchmarks import libraries as bench

    monkeypatch.setitem(sys.modules, "rsl_rl", None)
    with pytest.raises(SystemExit) as info:
        bench.main(["task=Cartpole", "libraries=rsl_rl", f"runs_dir={tmp_path / 'runs'}", f"out={tmp_path}"])
    assert info.value.code == "error: train.library=rsl_rl needs the rsl_rl package: pip install -e '.[rslrl]'"
    assert list(tmp_path.iterdir()) == []  # no runs/ dir, no log, no JSON


@pytest.mark.slow
def test_library_benchmark_stops_at_the_budget_and_writes_json(tmp_path):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, "-m", "benchmarks", "libraries", "task=Cartpole", "num_envs=16",
                           "budget_s=1", "libraries=rsl_rl", "device=cpu", f"runs_dir={tmp_path / 'runs'}",
                           f"out={tmp_path}"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    (path,) = tmp_path.glob("Cartpole_*_rl_libraries.json")
    (row,) = json.loads(path.read_text())["rows"]
    assert row["library"] == "rsl_rl" and row["reached_budget"] and row["train_time_s"] >= 1
    assert row["env_steps_per_s"] > 0 and row["frames"] == row["epochs"] * 16 * 16 and row["curve"]
    assert (tmp_path / "runs" / "bench_libraries_Cartpole_rsl_rl.log").is_file()  # in runs_dir, not the checkout's
