"""`isaacgym_envs.checkpoints.Checkpoint`: `checkpoint=` resolved once (auto, path, identity, library and agent),
then checked against the task with the one-line messages train.py prints; torch-free until `load_checkpoint`."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
import torch

from isaacgym_envs.checkpoints import Checkpoint, TrainingFinished, epoch_limit
from isaacgym_envs.rl.checkpoints import load_checkpoint
from isaacgym_envs.utils.errors import ConfigError

from conftest import ROOT

CARTPOLE = {"name": "Cartpole", "num_obs": 4, "num_actions": 1}


def saved(path, **state):
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save(state, path)
    return str(path)


def test_auto_resolves_to_the_newest_checkpoint_of_the_experiments_other_runs(tmp_path, capsys):
    runs = tmp_path / "runs"
    older = saved(runs / "exp_1" / "nn" / "exp.pth", model={}, task_info=CARTPOLE)
    newer = saved(runs / "exp_2" / "nn" / "last_exp_ep_3.pth", model={}, task_info=CARTPOLE)
    own = saved(runs / "exp_3" / "nn" / "exp.pth", model={}, task_info=CARTPOLE)  # this job's own run: never
    saved(runs / "other_1" / "nn" / "other.pth", model={})  # another experiment: never
    for age, path in enumerate((own, newer, older)):
        os.utime(path, (1000 - age * 100, 1000 - age * 100))
    checkpoint = Checkpoint.resolve("auto", run_dir=str(runs / "exp_3"), experiment="exp", test=False)
    assert checkpoint.path == newer and checkpoint.identity == CARTPOLE
    assert capsys.readouterr().out == f"checkpoint=auto: resuming {newer}\n"


def test_auto_without_an_earlier_run_starts_fresh_but_cannot_play(tmp_path, capsys):
    run_dir = str(tmp_path / "runs" / "exp_1")
    assert Checkpoint.resolve("auto", run_dir=run_dir, experiment="exp", test=False) is None
    assert capsys.readouterr().out == "checkpoint=auto: no earlier checkpoint, starting fresh\n"
    with pytest.raises(ConfigError) as error:
        Checkpoint.resolve("auto", run_dir=run_dir, experiment="exp", test=True)
    assert str(error.value) == "checkpoint=auto found no checkpoint of experiment 'exp' under runs/"
    assert Checkpoint.resolve("", run_dir=run_dir, experiment="exp", test=False) is None
    with pytest.raises(ConfigError, match="^checkpoint='missing.pth' not found$"):
        Checkpoint.resolve("missing.pth", run_dir=run_dir, experiment="exp", test=False)


def test_one_check_against_the_task_before_and_after_it_is_built(tmp_path):
    path = saved(tmp_path / "ant.pth", model={},
                 task_info={"name": "Ant", "num_obs": 60, "num_actions": 8, "observation_config": {"contacts": True}})
    read = Checkpoint.read(path)  # torch-free
    loaded = load_checkpoint(path)  # with torch
    assert read == loaded and read.identity["name"] == "Ant" and loaded.state["model"] == {}
    for checkpoint in (read, loaded):
        with pytest.raises(ConfigError) as error:
            checkpoint.check_task("Cartpole", 4, 1)
        assert str(error.value) == f"checkpoint={path!r} was made for task Ant, not Cartpole"
    with pytest.raises(ConfigError) as error:  # the config's action count, before the task module loads
        read.check_task("Ant", num_actions=2)
    assert str(error.value) == f"checkpoint={path!r} expects 8 actions; task Ant has 2 (task.env.numActions)"
    with pytest.raises(ConfigError) as error:  # the built task's sizes
        read.check_task("Ant", 61, 8)
    assert str(error.value) == f"checkpoint={path!r} expects 60 observations and 8 actions; task Ant has 61 and 8"
    with pytest.raises(ConfigError) as error:
        read.check_task("Ant", num_actions=8, env_value={"contacts": False}.get)
    assert str(error.value) == (f"checkpoint={path!r} was trained with task.env.contacts=true (60 observations); "
                                f"this run has task.env.contacts=false: add task.env.contacts=true to load it")
    read.check_task("Ant", 60, 8)
    read.check_task("Ant", num_actions="${oc.env:N}", env_value={}.get)  # not known yet: not compared
    Checkpoint(path).check_task("Cartpole", 4, 1)  # no identity (made elsewhere): nothing to check


def test_the_library_and_agent_that_made_it(tmp_path):
    ppo = Checkpoint.read(saved(tmp_path / "ppo.pth", model={}, task_info=CARTPOLE))
    sac = Checkpoint.read(saved(tmp_path / "sac.pth", actor={}, task_info={**CARTPOLE, "algo": "sac"}))
    rsl = saved(tmp_path / "model_5.pt", actor_state_dict={}, infos={**CARTPOLE, "library": "rsl_rl"})
    skrl = saved(tmp_path / "agent_5.pt", policy={}, task_info={**CARTPOLE, "library": "skrl"})
    assert (ppo.library, ppo.algo, sac.library, sac.algo) == ("rl_games", "a2c_continuous", "rl_games", "sac")
    assert [Checkpoint.read(p).library for p in (rsl, skrl)] == ["rsl_rl", "skrl"]
    assert Checkpoint.read(rsl).identity == {**CARTPOLE, "library": "rsl_rl"}  # rsl_rl's `infos`
    with pytest.raises(ConfigError) as error:
        sac.check_algo("a2c_continuous")
    assert str(error.value) == (f"checkpoint={sac.path!r} was made by rl_games' sac agent, not a2c_continuous: "
                                f"pass train=<Task>SAC")
    with pytest.raises(ConfigError, match="was made by rl_games' a2c_continuous agent, not sac: pass train=<Task>PPO"):
        ppo.check_algo("sac")
    messages = {(path, library): f"checkpoint={path!r} {what}" for path, library, what in (
        (rsl, "rl_games", "is not an rl_games checkpoint (no 'model' weights); rsl_rl made it: pass train=<Task>RslRl"),
        (skrl, "rsl_rl", "is not an rsl_rl checkpoint (no 'actor_state_dict'); skrl made it: pass train=<Task>Skrl"),
        (ppo.path, "skrl", "is not an skrl agent checkpoint (no 'policy' module); rl_games made it: pass "
                           "train=<Task>PPO"),
        (sac.path, "rsl_rl", "is not an rsl_rl checkpoint (no 'actor_state_dict'); rl_games made it: pass "
                             "train=<Task>SAC"))}
    for (path, library), message in messages.items():
        with pytest.raises(ConfigError) as error:
            load_checkpoint(path, library)
        assert str(error.value) == message
        with pytest.raises(ConfigError) as error:
            Checkpoint.read(path).check_library(library)  # the same answer without torch
        assert str(error.value) == message
    load_checkpoint(rsl, "rsl_rl").check_task("Cartpole", 4, 1)


def test_unreadable_and_foreign_files(tmp_path):
    truncated = tmp_path / "truncated.pth"
    truncated.write_bytes(b"PK\x03\x04 not a whole file")
    assert Checkpoint.read(str(truncated)) == Checkpoint(str(truncated))  # torch judges it
    with pytest.raises(ConfigError, match=r"is not a readable checkpoint \("):
        load_checkpoint(str(truncated))
    listed = str(tmp_path / "list.pth")
    torch.save([1, 2], listed)
    with pytest.raises(ConfigError, match=r"is not an rl_games checkpoint \(no 'model' weights\)$"):
        load_checkpoint(listed)
    with pytest.raises(ConfigError, match=r"is not a checkpoint of this project \(no task identity\)$"):
        load_checkpoint(listed, "rsl_rl")


def test_resolving_and_checking_leave_torch_unloaded(tmp_path):
    path = saved(tmp_path / "runs" / "exp_1" / "nn" / "exp.pth", actor_state_dict={}, infos=CARTPOLE)
    code = ("import sys\nfrom isaacgym_envs.checkpoints import Checkpoint\n"
            f"c = Checkpoint.resolve('auto', run_dir={str(tmp_path / 'runs' / 'exp_2')!r}, experiment='exp', "
            "test=True)\nc.check_task('Cartpole', 4, 1)\nprint(c.library, 'torch' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.stdout.splitlines() == [f"checkpoint=auto: playing back {path}", "rsl_rl False"], proc.stderr


def test_auto_for_a_playback_says_it_plays_back(tmp_path, capsys):
    path = saved(tmp_path / "runs" / "exp_1" / "nn" / "exp.pth", model={}, task_info=CARTPOLE)
    Checkpoint.resolve("auto", run_dir=str(tmp_path / "runs" / "exp_2"), experiment="exp", test=True)
    assert capsys.readouterr().out == f"checkpoint=auto: playing back {path}\n"


def test_a_checkpoint_at_or_past_the_last_epoch_is_a_finished_run(tmp_path):
    """Resuming it would train one epoch more (`epoch 3/2`) into a new run dir: the epoch is read without torch,
    and the run says it is finished instead."""
    path = saved(tmp_path / "last_Cartpole_ep_2.pth", model={}, epoch=2, task_info=CARTPOLE)
    read = Checkpoint.read(path)
    assert read.epoch == 2 and load_checkpoint(path).epoch == 2
    train = {"params": {"config": {"max_epochs": 100}}}
    assert epoch_limit(None, train) == (100, "train.params.config.max_epochs")
    assert epoch_limit(2, train) == (2, "max_iterations")
    assert epoch_limit(None, {"params": {"config": {"max_epochs": -1}}}) is None  # bounded by frames only
    assert epoch_limit(2, {"library": "rsl_rl"}) is None
    read.check_unfinished(epoch_limit(3, train))  # one epoch to go
    read.check_unfinished(None)
    for limit in (2, 1):
        with pytest.raises(TrainingFinished) as finished:
            read.check_unfinished(epoch_limit(limit, train))
        assert str(finished.value) == (f"training is finished: {path} is at epoch 2 of max_iterations={limit}; "
                                       f"nothing to do (raise max_iterations to train on)")
    with pytest.raises(TrainingFinished) as finished:  # the train config's own limit
        read.check_unfinished(epoch_limit(None, {"params": {"config": {"max_epochs": 2}}}))
    assert str(finished.value) == (f"training is finished: {path} is at epoch 2 of train.params.config.max_epochs=2; "
                                   f"nothing to do (raise max_iterations to train on)")
    Checkpoint.read(saved(tmp_path / "no_epoch.pth", model={})).check_unfinished((1, "max_iterations"))


def test_another_librarys_checkpoint_is_one_line_before_torch(tmp_path):
    """An rsl_rl checkpoint given to rl_games (or the reverse) says which train= loads it, before the task module
    and torch load (it used to come after the task was built: 8-9 s)."""
    rsl = saved(tmp_path / "model_5.pt", actor_state_dict={}, infos={**CARTPOLE, "library": "rsl_rl"})
    ppo = saved(tmp_path / "ppo.pth", model={}, task_info=CARTPOLE)
    code = ("import sys\nfrom isaacgym_envs.api import compose_with_run_dir\n"
            "from isaacgym_envs.utils.errors import ConfigError\n"
            f"for args in (['checkpoint={rsl}'], ['train=CartpoleSkrl', 'checkpoint={ppo}'], "
            f"['train=CartpoleSAC', 'checkpoint={ppo}', 'test=True']):\n"
            "    try:\n        compose_with_run_dir(['task=Cartpole', *args])\n"
            "    except ConfigError as error:\n        print(error)\n"
            "print('torch' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.stdout.splitlines() == [
        f"checkpoint={rsl!r} is not an rl_games checkpoint (no 'model' weights); rsl_rl made it: pass "
        f"train=<Task>RslRl",
        f"checkpoint={ppo!r} is not an skrl agent checkpoint (no 'policy' module); rl_games made it: pass "
        f"train=<Task>PPO",
        f"checkpoint={ppo!r} was made by rl_games' a2c_continuous agent, not sac: pass train=<Task>PPO",
        "False"], proc.stderr
