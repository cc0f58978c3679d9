"""Mistakes caught early: bad train/task values, bad checkpoints and miscased names are one line (exit 2, no run
dir) before the simulator loads; a run with no best checkpoint yet says so; too many worlds are one line."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from isaacgym_envs.api import compose
from isaacgym_envs.utils.errors import ConfigError

from conftest import ROOT

TRAIN = str(ROOT / "train.py")
HUMANOID_POLICY = ROOT / "assets" / "policies" / "Humanoid.pth"


def train_error(cwd: Path, *args: str) -> str:
    """Run train.py from `cwd`; assert exit 2, one line on stderr, no traceback and nothing left in `cwd`."""
    before = sorted(os.listdir(cwd))
    proc = subprocess.run([sys.executable, TRAIN, *args], cwd=cwd, capture_output=True, text=True, timeout=300)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert len(lines) == 1 and "Traceback" not in proc.stdout + proc.stderr, proc.stderr
    assert sorted(os.listdir(cwd)) == before  # no runs/ dir, no outputs/
    assert lines[0].startswith("error: ")
    return lines[0][len("error: "):]


def compose_error(*overrides: str) -> str:
    with pytest.raises(ConfigError) as info:
        compose(overrides)
    assert "\n" not in str(info.value)
    return str(info.value)


# Item 2: every value the RL library reads is type-checked with the rest.

@pytest.mark.parametrize("overrides, message", [
    (["task=Ant", "train.params.config.learning_rate=fast"],
     "train.params.config.learning_rate='fast' is not allowed: it must be a number (cfg/train/AntPPO.yaml)"),
    (["train.params.config.horizon_length=1.5"],
     "train.params.config.horizon_length=1.5 is not allowed: it must be an integer (cfg/train/CartpolePPO.yaml)"),
    (["train.params.config.normalize_input=3"],
     "train.params.config.normalize_input=3 is not allowed: it must be true or false"),
    (["train.params.config.lr_schedule=cosine"],
     "train.params.config.lr_schedule='cosine' is not allowed: it must be null or 'adaptive' or 'linear' or"),
    (["train.params.config.minibatch_size=most"],
     "train.params.config.minibatch_size='most' is not allowed: it must be an integer or 'auto'"),
    (["train.params.config.gamma=1.5"], "train.params.config.gamma=1.5 is not allowed: it must be in [0, 1]"),
    (["train.params.config.learning_rate=0"], "train.params.config.learning_rate=0 is not allowed: it must be > 0"),
    (["train=CartpoleSAC", "train.params.config.batch_size=big"],
     "train.params.config.batch_size='big' is not allowed: it must be an integer (cfg/train/CartpoleSAC.yaml)"),
    (["train=CartpoleRslRl", "train.runner.algorithm.learning_rate=fast"],
     "train.runner.algorithm.learning_rate='fast' is not allowed: it must be a number"),
    (["train=CartpoleRslRl", "train.runner.actor.obs_normalization=maybe"],
     "train.runner.actor.obs_normalization='maybe' is not allowed: it must be true or false"),
    (["train=CartpoleSkrl", "train.runner.agent.rollouts=many"],
     "train.runner.agent.rollouts='many' is not allowed: it must be an integer"),
    (["task=Ant", "task.env.headingWeight=fast"],
     "task.env.headingWeight='fast' is not allowed: it must be a number, as in cfg/task/Ant.yaml (0.5)"),
    (["task=Humanoid", "task.env.episodeLength=abc"],  # a key Humanoid's YAML inherits through its defaults
     "task.env.episodeLength='abc' is not allowed: it must be a number, as in cfg/task/Humanoid.yaml"),
    (["task=Ant", "task.randomize=maybe"], "task.randomize='maybe' is not allowed: it must be true or false"),
])
def test_bad_values_are_one_line(overrides, message):
    assert compose_error(*overrides).startswith(message)


def test_every_shipped_train_config_passes_the_value_checks():
    for path in sorted((ROOT / "cfg" / "train").glob("*.yaml")):
        task = next(t for t in ("CartpoleCamera", "Cartpole", "AnymalTerrain", "Anymal", "Ant", "Humanoid",
                                "ShadowHand", "FrankaCabinet", "FrankaCubeStack", "Go1", "G1")
                    if path.stem.startswith(t))
        assert compose([f"task={task}", f"train={path.stem}"]).task.name == task


def test_bad_train_value_from_train_py_exits_2_with_no_run_dir(tmp_path):
    assert train_error(tmp_path, "task=Ant", "train.params.config.learning_rate=fast").startswith(
        "train.params.config.learning_rate='fast' is not allowed")


# Item 3: checkpoints that cannot be played are found before the simulator loads.

def test_missing_checkpoint_is_found_before_the_task_loads(tmp_path):
    assert train_error(tmp_path, "checkpoint=nonexistent.pth", "test=True") == "checkpoint='nonexistent.pth' not found"


def test_checkpoint_of_another_task_is_found_before_the_task_loads(tmp_path):
    message = train_error(tmp_path, "task=Ant", "test=True", f"checkpoint={HUMANOID_POLICY}")
    assert message == f"checkpoint='{HUMANOID_POLICY}' was made for task Humanoid, not Ant"


def test_task_identity_is_read_without_torch():
    from isaacgym_envs.checkpoints import read_task_identity

    assert read_task_identity(str(HUMANOID_POLICY)) == {"name": "Humanoid", "num_obs": 76, "num_actions": 21}
    code = (f"import sys; from isaacgym_envs.checkpoints import read_task_identity; "
            f"print(read_task_identity({str(HUMANOID_POLICY)!r})['name'], 'torch' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.stdout.split() == ["Humanoid", "False"], proc.stderr


def fake_checkpoint(path: Path, **info) -> Path:
    torch.save({"model": {"w": torch.zeros(2, 2)}, "epoch": 3, "task_info": info}, path)
    return path


def test_checkpoint_with_another_observation_or_action_size(tmp_path):
    other_obs = fake_checkpoint(tmp_path / "obs5.pth", name="Cartpole", num_obs=5, num_actions=1)
    other_act = fake_checkpoint(tmp_path / "act2.pth", name="Cartpole", num_obs=4, num_actions=2)
    assert train_error(tmp_path, "task=Cartpole", "test=True", f"checkpoint={other_act}") == (
        f"checkpoint='{other_act}' expects 2 actions; task Cartpole has 1 (task.env.numActions)")
    assert train_error(tmp_path, "task=Cartpole", "test=True", f"checkpoint={other_obs}") == (
        f"checkpoint='{other_obs}' expects 5 observations and 1 actions; task Cartpole has 4 and 1")


def shadow_hand_identity(observation_type: str) -> dict:
    """What a ShadowHand run of `observation_type` records in its checkpoints (no simulator: a stand-in task)."""
    from types import SimpleNamespace

    from isaacgym_envs.checkpoints import task_identity
    from isaacgym_envs.tasks.shadow_hand import ShadowHand, ShadowHandEnvConfig, observation_size

    env = ShadowHandEnvConfig(observationType=observation_type)
    task = SimpleNamespace(cfg=SimpleNamespace(name="ShadowHand", env=env), num_obs=observation_size(observation_type),
                           num_actions=20, obs_config_keys=ShadowHand.obs_config_keys)
    return task_identity(task)


def test_checkpoints_record_the_config_that_decides_the_observation(tmp_path):
    from isaacgym_envs.checkpoints import read_task_identity

    identity = shadow_hand_identity("openai")
    assert identity["observation_config"] == {"observations": ["state"], "observationType": "openai",
                                              "asymmetric_observations": False}
    assert read_task_identity(str(fake_checkpoint(tmp_path / "sh.pth", **identity))) == identity  # torch-free read


def test_any_recorded_config_value_is_plain():
    """A task's own obs_config_keys may name any value: saving a checkpoint never fails on it."""
    from pathlib import PurePosixPath

    from isaacgym_envs.checkpoints import plain_value
    from isaacgym_envs.config import CameraConfig

    assert plain_value([CameraConfig(name="front")])[0]["width"] == 64
    assert plain_value({"path": PurePosixPath("a/b"), "sizes": (1, 2)}) == {"path": "a/b", "sizes": [1, 2]}


def test_checkpoint_of_another_observation_type_is_one_line_before_torch(tmp_path):
    """ShadowHand trained on `openai` observations (42) played back with the default `full_state` (162): the key,
    both values and the override that plays it, from the config alone (no task module, no torch)."""
    path = fake_checkpoint(tmp_path / "openai.pth", **shadow_hand_identity("openai"))
    assert train_error(tmp_path, "task=ShadowHand", "test=True", f"checkpoint={path}") == (
        f"checkpoint='{path}' was trained with task.env.observationType=openai (42 observations); this run has "
        f"task.env.observationType=full_state: add task.env.observationType=openai to load it")
    code = ("import sys; from isaacgym_envs.api import compose_with_run_dir; from isaacgym_envs.utils.errors import "
            f"ConfigError\ntry: compose_with_run_dir(['task=ShadowHand', 'checkpoint={path}', "
            "'task.env.asymmetric_observations=true', 'task.env.observationType=openai'])\n"
            "except ConfigError as e: print(e)\nprint('torch' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert proc.stdout.splitlines() == [
        f"checkpoint='{path}' was trained with task.env.asymmetric_observations=false (42 observations); this run has "
        f"task.env.asymmetric_observations=true: add task.env.asymmetric_observations=false to load it",
        "False"], proc.stderr
    assert compose(["task=ShadowHand", f"checkpoint={path}", "task.env.observationType=openai"]).task.name


def test_checkpoint_of_other_images_or_state_is_one_line_before_torch(tmp_path):
    """Every task records `task.env.observations` (what the policy sees): a CartpoleCamera policy of the image alone
    played back with image and state."""
    path = fake_checkpoint(tmp_path / "image.pth", name="CartpoleCamera", num_obs=0, num_actions=1,
                           observation_config={"observations": ["front/rgb"]})
    assert train_error(tmp_path, "task=CartpoleCamera", "test=True", f"checkpoint={path}",
                       "task.env.observations=[front/rgb,state]") == (
        f"checkpoint='{path}' was trained with task.env.observations=[front/rgb]; this run has "
        f"task.env.observations=[front/rgb,state]: add task.env.observations=[front/rgb] to load it")


def test_checkpoint_of_another_network_is_one_line():
    """Weights of another `train.params.network` (here other units) are one line, not torch's state-dict dump."""
    from isaacgym_envs.rl.checkpoints import weights_fit

    with pytest.raises(ConfigError) as info, weights_fit("p.pth"):
        torch.nn.Linear(4, 64).load_state_dict(torch.nn.Linear(4, 32).state_dict())
    assert str(info.value) == (
        "checkpoint='p.pth' does not fit this policy network (made with another train.params.network?): size "
        "mismatch for weight: copying a param with shape torch.Size([32, 4]) from checkpoint, the shape in current "
        "model is torch.Size([64, 4]).")
    with pytest.raises(RuntimeError, match="other"), weights_fit("p.pth"):  # other errors pass through
        raise RuntimeError("other")


def test_playing_a_checkpoint_with_another_network_exits_2(tmp_path):
    message = train_error(tmp_path, "task=Humanoid", "test=True", f"checkpoint={HUMANOID_POLICY}", "num_envs=2",
                          "sim_device=cpu", "rl_device=cpu", "headless=True",
                          "train.params.network.mlp.units=[64,32,16]")
    assert message.startswith(f"checkpoint='{HUMANOID_POLICY}' does not fit this policy network"), message
    assert "size mismatch for a2c_network.actor_mlp.0.weight" in message


def test_checkpoint_without_task_identity_is_judged_by_its_weight_shapes(tmp_path):
    from isaacgym_envs.rl.checkpoints import preflight_checkpoint

    path = tmp_path / "elsewhere.pth"  # rl_games' own layout: input normalizer and mean head, no task_info
    weights = {"running_mean_std.running_mean": torch.zeros(7), "a2c_network.mu.weight": torch.zeros(1, 32)}
    torch.save({"model": weights}, path)
    with pytest.raises(ConfigError) as info:
        preflight_checkpoint(str(path), "Cartpole", 4, 1)
    assert str(info.value) == (f"checkpoint='{path}' holds a policy for 7 observations and 1 actions (from its "
                               f"weights); task Cartpole has 4 and 1")
    preflight_checkpoint(str(path), "MyTask", 7, 1)  # it fits


def test_expected_observation_size_follows_the_config():
    from isaacgym_envs.checkpoints import expected_num_obs

    for overrides, size in ((["task=Ant"], 60), (["task=ShadowHand", "task.env.observationType=openai"], 42),
                            (["task=CartpoleCamera"], None)):
        config = compose(overrides)
        assert expected_num_obs(config.task_class, config.task) == size, overrides


# Item 4: names that differ only in case, or by a typo.

@pytest.mark.parametrize("override, hint", [("task=humanoid", "Did you mean 'Humanoid'?"),
                                            ("task=shadowhand", "Did you mean 'ShadowHand'?"),
                                            ("train=antppo", "Did you mean 'AntPPO'?"),
                                            ("train=CartpoleRslrl", "Did you mean 'CartpoleRslRl'?")])
def test_task_and_train_names_get_a_hint(override, hint):
    message = compose_error(override)
    assert f"'. {hint} Available: " in message, message


def test_unrelated_name_gets_no_hint():
    assert "Did you mean" not in compose_error("task=Zebra_Crossing_99")


# Item 5: the README's playback line after a run too short for a best checkpoint.

def short_run(runs: Path, name: str, checkpoints: list[str], save_best_after: int = 10) -> Path:
    run = runs / name
    (run / "nn").mkdir(parents=True)
    for checkpoint in checkpoints:
        (run / "nn" / checkpoint).write_bytes(b"")
    (run / "config.yaml").write_text(f"train:\n  params:\n    config:\n      save_best_after: {save_best_after}\n")
    return run


def test_newest_run_without_a_best_checkpoint_says_why_and_lists_what_it_has(tmp_path):
    runs = tmp_path / "runs"
    short_run(runs, "Cartpole_2026-01-01_10-00-00", ["Cartpole.pth", "last_Cartpole_ep_100_rew_490.pth"])
    short_run(runs, "Cartpole_2026-01-02_10-00-00", ["last_Cartpole_ep_5_rew_2.3.pth"])
    (runs / "Cartpole").symlink_to("Cartpole_2026-01-02_10-00-00")
    message = train_error(tmp_path, "task=Cartpole", "test=True", "checkpoint=runs/Cartpole/nn/Cartpole.pth")
    assert message == (
        "checkpoint='runs/Cartpole/nn/Cartpole.pth' not found: run Cartpole_2026-01-02_10-00-00 (the newest of "
        "experiment 'Cartpole', runs/Cartpole links to it) has no best checkpoint yet: rl_games writes Cartpole.pth "
        "when the mean episode reward improves, from epoch save_best_after=10 on "
        "(train.params.config.save_best_after); its checkpoints: runs/Cartpole/nn/last_Cartpole_ep_5_rew_2.3.pth")
    assert "2026-01-01" not in message  # never the older run's file


# Item 6: one voice for every library.

LIBRARY_NOISE = ("MAX EPOCHS NUM", "Seed:", "saving next best rewards", "Learning iteration", "Actor Model",
                 "Resolved observation sets", "\x1b[")


@pytest.mark.parametrize("train", ["CartpoleSAC", "CartpoleRslRl", "CartpoleSkrl"])
def test_every_library_prints_what_rl_games_ppo_prints(tmp_path, train):
    proc = subprocess.run([sys.executable, TRAIN, "task=Cartpole", f"train={train}", "num_envs=8", "max_iterations=3",
                           "sim_device=cpu", "rl_device=cpu", "headless=True"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert proc.stderr == ""  # no second, coloured seed line
    lines = [line for line in proc.stdout.strip().splitlines() if not line.startswith("note: ")]  # the engine note
    assert [line.split(" | ")[0] for line in lines[:3]] == ["epoch 1/3", "epoch 2/3", "epoch 3/3"], lines
    assert all(re.fullmatch(r"epoch \d/3 \| [\d,]+ steps/s \| (reward|no episode).* \| ETA .*", line)
               for line in lines[:3]), lines
    assert lines[3].startswith("training finished: 3 epochs, ") and " env steps in " in lines[3], lines
    (checkpoints,) = [line for line in lines if line.startswith("checkpoints: ")]
    listed = re.findall(r"(\S+) \((?:best|last)\)", checkpoints)
    assert listed and all(Path(path).is_file() for path in listed), checkpoints
    assert any(line.startswith("latest run of experiment 'Cartpole': ") for line in lines)
    assert lines[-1].startswith("run dir: ")
    for noise in LIBRARY_NOISE:
        assert noise not in proc.stdout, noise


# Item 7: more worlds than memory holds.

def test_worlds_that_do_not_fit_name_the_estimate_and_the_largest_num_envs():
    from isaacgym_envs.memory import MARGIN, check_recorded_worlds_fit, recorded_bytes_per_world

    per_world = recorded_bytes_per_world()["Ant"] * MARGIN  # benchmarks/results: measured on an H100
    check_recorded_worlds_fit("Ant", 1000, int(per_world * 1000), "of RAM")  # exactly fits: no error
    with pytest.raises(ConfigError) as info:
        check_recorded_worlds_fit("Ant", 1001, int(per_world * 1000), "of RAM")
    message = str(info.value)
    assert message.startswith(f"num_envs=1001 will not fit: Ant needs about {per_world / 1024:.0f} KiB per world")
    assert message.endswith("of RAM is available; the largest num_envs that fits is about 1000")
    check_recorded_worlds_fit("MyTask", 10**12, 1, "of RAM")  # no recorded size: not checked


def test_too_many_worlds_from_train_py_exits_2_before_anything(tmp_path):
    message = train_error(tmp_path, "task=Ant", "num_envs=1000000000", "sim_device=cpu", "rl_device=cpu",
                          "headless=True", "max_iterations=1")
    assert message.startswith("num_envs=1000000000 will not fit: Ant on MuJoCo C needs about ")  # a CPU training peak
    assert "of RAM is available" in message
    fits = int(message.rsplit(" ", 1)[1])
    assert 0 < fits < 10**9


# Item 8: the smaller things.

def test_sweep_job_dirs_are_named_by_what_varies(tmp_path):
    from isaacgym_envs import sweep

    argv = ["-m", "task=Cartpole", "num_envs=8", "max_iterations=1", "seed=1,2", "hydra.sweep.dir=x"]
    assert sweep.name_jobs_by_what_varies(argv)[-1] == (
        "hydra.job.config.override_dirname.exclude_keys=[max_iterations,num_envs,task,train]")
    assert sweep.name_jobs_by_what_varies(["task=Cartpole", "seed=1"]) == ["task=Cartpole", "seed=1"]
    proc = subprocess.run([sys.executable, TRAIN, "-m", "task=Cartpole", "num_envs=8", "max_iterations=1",
                           "sim_device=cpu", "rl_device=cpu", "headless=True", "seed=1,2",
                           f"hydra.sweep.dir={tmp_path / 'sweep'}"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    jobs = sorted(p.name for p in (tmp_path / "sweep").iterdir() if p.is_dir() and p.name[0].isdigit())
    assert jobs == ["0_seed=1", "1_seed=2"]
    assert not list((tmp_path / "sweep").rglob("train.log"))  # no empty log file per job


def test_a_run_dir_has_no_empty_train_log():
    from isaacgym_envs.api import compose_config

    logging_cfg = compose_config(["task=Cartpole"], return_hydra_config=True).hydra.job_logging
    assert list(logging_cfg.handlers) == ["console"] and list(logging_cfg.root.handlers) == ["console"]


class _FakeRenderer:
    def render(self):
        import numpy as np

        return np.zeros((32, 32, 3), dtype=np.uint8)

    def close(self) -> None:
        pass


def test_a_video_cut_short_by_the_end_of_the_run_says_so(tmp_path, capsys):
    from types import SimpleNamespace

    from isaacgym_envs.render import VideoRecorder

    recorder = VideoRecorder(SimpleNamespace(dt=1 / 60), str(tmp_path), every=10, length=4, renderer=_FakeRenderer())
    for _ in range(13):  # a full clip at steps 0-3, then 3 of 4 frames from step 10 when the run ends
        recorder.after_step()
    recorder.close()
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines == [f"video: {tmp_path}/rl-video-step-0.mp4 (4 frames)",
                     f"video: {tmp_path}/rl-video-step-10.mp4 (3 frames of capture_video_len=4: cut short, the run "
                     f"ended before the clip was complete)"]
