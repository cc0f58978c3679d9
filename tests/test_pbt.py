"""Population-based training (docs/pbt.md): mutation, replacement, the workspace, the objective, a population."""

from __future__ import annotations

import copy
import json
import math
import os
import random
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import torch
import yaml

from isaacgym_envs.api import compose
from isaacgym_envs.config import MUTATION_FUNCTIONS, PbtConfig, merge_into_schema
from isaacgym_envs.pbt import mutation
from isaacgym_envs.pbt import workspace as ws
from isaacgym_envs.pbt.learner import choose, mutable_params
from isaacgym_envs.pbt.summary import read_population
from isaacgym_envs.rl.checkpoints import atomic_torch_save
from isaacgym_envs.rl.rlgames import TrueObjective
from isaacgym_envs.utils.errors import ConfigError

from conftest import ROOT, run_train

# -- IsaacGymEnvs' definitions, verbatim (isaacgymenvs/pbt/mutation.py, Copyright (c) 2018-2023 NVIDIA Corporation,
# BSD-3-Clause), the reference the port must match draw for draw.


def ige_mutate_float(x, change_min=1.1, change_max=1.5):
    perturb_amount = random.uniform(change_min, change_max)

    # mutation direction
    new_value = x / perturb_amount if random.random() < 0.5 else x * perturb_amount
    return new_value


def ige_mutate_float_min_1(x, **kwargs):
    new_value = ige_mutate_float(x, **kwargs)
    new_value = max(1.0, new_value)
    return new_value


def ige_mutate_eps_clip(x, **kwargs):
    new_value = ige_mutate_float(x, **kwargs)
    new_value = max(0.01, new_value)
    new_value = min(0.3, new_value)
    return new_value


def ige_mutate_mini_epochs(x, **kwargs):
    change_amount = 1
    new_value = x + change_amount if random.random() < 0.5 else x - change_amount
    new_value = max(1, new_value)
    new_value = min(8, new_value)
    return new_value


def ige_mutate_discount(x, **kwargs):
    inv_x = 1.0 - x
    new_inv_x = ige_mutate_float(inv_x, change_min=1.1, change_max=1.2)
    new_value = 1.0 - new_inv_x
    return new_value


IGE = {"mutate_float": ige_mutate_float, "mutate_float_min_1": ige_mutate_float_min_1,
       "mutate_eps_clip": ige_mutate_eps_clip, "mutate_mini_epochs": ige_mutate_mini_epochs,
       "mutate_discount": ige_mutate_discount}


def ige_mutate(params, mutations, mutation_rate, pbt_change_min, pbt_change_max):
    mutated_params = copy.deepcopy(params)
    for param, param_value in params.items():
        if random.random() > mutation_rate:
            continue
        mutation_func = IGE[mutations[param]]
        mutated_value = mutation_func(param_value, change_min=pbt_change_min, change_max=pbt_change_max)
        mutated_params[param] = mutated_value
    return mutated_params


VALUES = {"mutate_float": [3e-4, 1.0, 0.1, -10.0], "mutate_float_min_1": [0.5, 1.0, 4.0],
          "mutate_eps_clip": [0.2, 0.011, 0.29], "mutate_mini_epochs": [1, 4, 8], "mutate_discount": [0.99, 0.95]}


@pytest.mark.parametrize("name", MUTATION_FUNCTIONS)
def test_mutation_functions_match_isaacgymenvs_draw_for_draw(name):
    ours, theirs = mutation.FUNCTIONS[name], IGE[name]
    for seed in range(200):
        for x in VALUES[name]:
            for change in ((1.1, 1.5), (1.2, 2.0)):
                random.seed(seed)
                expected = theirs(x, change_min=change[0], change_max=change[1])
                random.seed(seed)
                assert ours(x, change_min=change[0], change_max=change[1]) == expected  # the `random` module
                assert ours(x, change_min=change[0], change_max=change[1],
                            rng=random.Random(seed)) == expected  # a seeded generator draws the same stream


def test_mutate_matches_isaacgymenvs_and_the_schema_names_every_function():
    assert tuple(mutation.FUNCTIONS) == MUTATION_FUNCTIONS
    mutations = yaml.safe_load((ROOT / "cfg/pbt/mutation/default_mutation.yaml").read_text())
    params = {"train.params.config.reward_shaper.scale_value": 0.1, "train.params.config.learning_rate": 3e-4,
              "train.params.config.grad_norm": 1.0, "train.params.config.entropy_coef": 0.0,
              "train.params.config.critic_coef": 4.0, "train.params.config.bounds_loss_coef": 1e-4,
              "train.params.config.e_clip": 0.2, "train.params.config.mini_epochs": 8,
              "train.params.config.gamma": 0.99}
    changed = 0
    for seed in range(100):
        random.seed(seed)
        expected = ige_mutate(params, mutations, 0.15, 1.1, 1.5)
        assert mutation.mutate(params, mutations, 0.15, 1.1, 1.5, rng=random.Random(seed)) == expected
        changed += expected != params
    assert changed > 50  # with 9 parameters at rate 0.15, most draws change something


# -- the replacement rule on constructed populations ------------------------------------------------------------
def pbt(**values) -> PbtConfig:
    return PbtConfig(enabled=True, num_policies=8, **values)


def test_the_worst_learner_far_behind_takes_the_weights_of_one_of_the_best():
    objectives = [10.0, 9.0, 8.0, 7.0, 6.0, 5.0, 4.0, 1.0]  # learner 7 is the worst
    sources = set()
    for seed in range(50):
        decision = choose(7, objectives, 1.0, 1.0, pbt(), random.Random(seed))
        assert decision.action == "replace"
        sources.add(decision.source)
    assert sources == {0, 1, 2}  # the best ceil(0.3 x 8) = 3, each drawn


def test_learners_outside_the_worst_fraction_keep_training():
    objectives = [10.0, 9.0, 8.0, 7.0, 6.0, 5.0, 4.0, 1.0]
    for idx in range(7):  # ceil(0.125 x 8) = 1: only learner 7 is among the worst
        assert choose(idx, objectives, objectives[idx], objectives[idx], pbt(), random.Random(0)).action == "keep"
    wider = pbt(replace_fraction_worst=0.3)  # ceil(2.4) = 3 worst: 5, 6, 7
    assert choose(5, objectives, 5.0, 5.0, wider, random.Random(0)).action == "replace"


def test_a_worst_learner_close_to_the_best_only_mutates():
    objectives = [10.0, 9.99, 9.98, 9.97, 9.96, 9.95, 9.94, 9.93]
    decision = choose(7, objectives, 9.93, 9.93, pbt(), random.Random(0))
    assert decision.action == "mutate" and decision.source == 7
    # The absolute threshold alone: a lead of 0.05 is 0.5 % of 10, below 5 %; at frac_absolute 0 it replaces.
    assert choose(7, objectives, 9.93, 9.93, pbt(replace_threshold_frac_std=0.0,
                                                 replace_threshold_frac_absolute=0.0), random.Random(0)).action \
        == "replace"


def test_the_std_threshold_leaves_out_the_worst_fifth():
    # Learner 0 collapsed: with it the spread would be huge and block every replacement; IsaacGymEnvs drops the
    # worst floor(0.2 x 8) = 1 from the std, so learner 7 (behind the best by 3, std of the rest ~1) is replaced.
    objectives = [-1000.0, 20.0, 20.0, 19.0, 19.0, 18.0, 17.0, 16.0]
    decision = choose(0, objectives, -1000.0, -1000.0, pbt(replace_fraction_worst=0.25), random.Random(0))
    assert decision.action == "replace"
    decision = choose(7, objectives, 16.0, 16.0, pbt(replace_fraction_worst=0.25), random.Random(0))
    assert decision.action == "replace", decision.reason


def test_a_learner_that_reached_the_best_this_iteration_keeps_training():
    objectives = [10.0, 9.0, 8.0, 7.0, 6.0, 5.0, 4.0, 1.0]
    assert choose(7, objectives, 1.0, 8.5, pbt(), random.Random(0)).action == "keep"  # 8.5 >= min(10, 9, 8)


def test_no_replacement_while_half_the_population_has_no_record():
    objectives = [10.0, None, None, None, None, 9.0, None, 1.0]  # 3 known <= max(2, 8 // 2) = 4
    assert choose(7, objectives, 1.0, 1.0, pbt(), random.Random(0)).action == "keep"
    objectives[1] = 9.5  # 4 known: still not more than 4
    assert choose(7, objectives, 1.0, 1.0, pbt(), random.Random(0)).action == "keep"
    objectives[2] = 9.4  # 5 known, but a learner without a record ranks below all (IsaacGymEnvs: -1e9), so the
    assert choose(7, objectives, 1.0, 1.0, pbt(), random.Random(0)).action == "keep"  # worst 1 is learner 3
    assert choose(7, objectives, 1.0, 1.0, pbt(replace_fraction_worst=0.5), random.Random(0)).action == "replace"


def test_dbg_mode_steps_a_single_learner():
    single = PbtConfig(enabled=True, num_policies=1, dbg_mode=True)
    assert choose(0, [5.0], 5.0, 5.0, single, random.Random(0)).action == "mutate"
    assert choose(0, [5.0], 5.0, 5.0, PbtConfig(enabled=True, num_policies=1), random.Random(0)).action == "keep"


# -- config -----------------------------------------------------------------------------------------------------
def test_isaacgymenvs_pbt_command_line_composes():
    """IsaacGymEnvs' isaacgymenvs/pbt/experiments/ant_pbt.py command line, learner 2, as it is written there."""
    line = ("task=Ant headless=True max_iterations=10000 num_envs=2048 seed=-1 train.params.config.save_frequency=2000 "
            "wandb_activate=False wandb_group=pbt_ant wandb_entity=your_wandb_entity wandb_project=your_wandb_project "
            "pbt=pbt_default pbt.num_policies=3 pbt.workspace=workspace_ant pbt.initial_delay=10000000 "
            "pbt.interval_steps=5000000 pbt.start_after=10000000 pbt/mutation=ant_mutation pbt.policy_idx=2")
    config = compose(line.split())
    assert config.pbt.enabled and config.pbt.policy_idx == 2 and config.pbt.num_policies == 3
    assert (config.pbt.interval_steps, config.pbt.start_after, config.pbt.initial_delay) == (5e6, 1e7, 1e7)
    assert config.pbt.mutation["task.env.headingWeight"] == "mutate_float"
    assert not compose([]).pbt.enabled  # no_pbt is the default


def test_pbt_default_yaml_holds_isaacgymenvs_values_and_the_schema_defaults():
    values = yaml.safe_load((ROOT / "cfg/pbt/pbt_default.yaml").read_text())
    values.pop("defaults")
    default = PbtConfig()
    assert values.pop("enabled") is True and default.enabled is False  # no_pbt's value is the schema's
    assert values == {key: getattr(default, key) for key in values}
    assert values["interval_steps"] == 10_000_000 and values["replace_fraction_worst"] == 0.125  # IsaacGymEnvs'


@pytest.mark.parametrize("task, mutations", [("Cartpole", "default_mutation"), ("Ant", "ant_mutation"),
                                             ("Humanoid", "humanoid_mutation"),
                                             ("ShadowHand", "shadow_hand_mutation")])
def test_every_shipped_mutation_key_is_in_its_tasks_config(task, mutations):
    config = compose([f"task={task}", "pbt=pbt_default", f"pbt/mutation={mutations}"])
    params, missing = mutable_params(config.resolved, config.pbt)
    assert missing == [] and len(params) == len(config.pbt.mutation)
    assert all(isinstance(v, (int, float)) for v in params.values())  # "3e-4" read as a float


@pytest.mark.parametrize("override, message", [
    ("pbt.policy_idx=4", "pbt.policy_idx=4 is not allowed: it must be in 0..3"),
    ("pbt.replace_fraction_worst=0", "pbt.replace_fraction_worst=0.0 is not allowed: it must be in (0, 1]"),
    ("pbt.change_min=0.9", "they must satisfy 1 <= change_min <= change_max"),
    ("pbt.intervl_steps=5", "Did you mean 'interval_steps'?"),
])
def test_bad_pbt_values_are_one_line_errors(override, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        compose(["pbt=pbt_default", "pbt.num_policies=4", override])


def test_an_unknown_mutation_function_is_a_one_line_error():
    with pytest.raises(ConfigError, match=r"'mutate_gama' is not a mutation function; allowed: mutate_float, "):
        merge_into_schema(PbtConfig, {"mutation": {"train.params.config.gamma": "mutate_gama"}}, "pbt", "cfg/pbt")


def test_pbt_with_another_algorithm_is_a_one_line_error_before_any_run_dir(tmp_path):
    with pytest.raises(ConfigError, match=re.escape("pbt=pbt_default trains rl_games' PPO (train=<Task>PPO), not "
                                                    "rsl_rl; or pass pbt=no_pbt")):
        compose(["pbt=pbt_default", "train=CartpoleRslRl"])
    done = run_train("pbt=pbt_default", "train=CartpoleSAC", f"hydra.run.dir={tmp_path / 'run'}", timeout=300)
    assert done.returncode == 2, done.stderr
    assert done.stderr.strip().splitlines()[-1] == ("error: pbt=pbt_default trains rl_games' PPO (train=<Task>PPO), "
                                                    "not sac; or pass pbt=no_pbt")
    assert not (tmp_path / "run").exists()


# -- the objective ----------------------------------------------------------------------------------------------
def test_true_objective_is_known_once_every_env_finished_an_episode():
    tracker = TrueObjective(3, torch.device("cpu"))
    tracker.update(torch.tensor([1.0, 2.0, 3.0]), torch.tensor([True, False, False]))
    tracker.update(torch.tensor([5.0, 7.0, 0.0]), torch.tensor([False, True, False]))
    assert tracker.mean() is None  # env 2 has not finished one yet
    tracker.update(torch.tensor([9.0, 9.0, 4.0]), torch.tensor([False, False, True]))
    assert tracker.mean() == pytest.approx((1.0 + 7.0 + 4.0) / 3)  # each env's value at its last episode end
    tracker.update(torch.tensor([6.0, 0.0, 0.0]), torch.tensor([True, False, False]))
    assert tracker.mean() == pytest.approx((6.0 + 7.0 + 4.0) / 3)


# -- the workspace ----------------------------------------------------------------------------------------------
def publish(folder: str, idx: int, iteration: int, size: int = 1 << 18) -> None:
    path = ws.checkpoint_path(folder, idx, iteration)
    atomic_torch_save({"model": torch.full((size,), float(iteration)), "frame": iteration}, path)
    ws.write_entry(folder, idx, iteration, {"iteration": iteration, "true_objective": float(iteration),
                                            "frame": iteration, "params": {}, "checkpoint": path})


def test_a_reader_never_sees_a_half_written_checkpoint(tmp_path):
    """A learner reads the newest record while another writes records and ~1 MB checkpoints as fast as it can:
    every record it finds points to a checkpoint that loads whole."""
    folder, done, problems, seen = str(tmp_path), threading.Event(), [], set()

    def writer():
        for iteration in range(1, 40):
            publish(folder, 1, iteration)
        done.set()

    thread = threading.Thread(target=writer)
    thread.start()
    while not done.is_set() or len(seen) == 0:
        entry = ws.read_entry(folder, 1)
        if entry is None:
            continue
        try:
            state = torch.load(entry["checkpoint"], weights_only=False)
            if not torch.equal(state["model"], torch.full((1 << 18,), float(entry["iteration"]))):
                problems.append(f"iteration {entry['iteration']}: wrong contents")
        except Exception as error:
            problems.append(f"iteration {entry['iteration']}: {type(error).__name__}")
        seen.add(entry["iteration"])
    thread.join()
    assert not problems and len(seen) > 1


def test_a_write_that_fails_midway_leaves_the_previous_record(tmp_path, monkeypatch):
    folder = str(tmp_path)
    publish(folder, 0, 1)

    def half_then_fail(state, f, *args, **kwargs):
        f.write(b"PK\x03\x04 half a checkpoint")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(torch, "save", half_then_fail)
    with pytest.raises(ConfigError, match="000002.pth"):  # storage errors are one OutputError line naming the file
        publish(folder, 0, 2)
    assert sorted(os.listdir(ws.policy_dir(folder, 0))) == ["000001.pth", "000001.yaml"]  # no partial file
    assert ws.read_entry(folder, 0)["iteration"] == 1


def test_population_records_at_equal_or_less_experience(tmp_path):
    folder = str(tmp_path)
    for idx, iterations in ((0, (1, 2, 3)), (1, (1, 4)), (2, ())):
        for iteration in iterations:
            publish(folder, idx, iteration, size=4)
    population = ws.read_population(folder, 3, max_iteration=3)
    assert population[0]["iteration"] == 3 and population[1]["iteration"] == 1 and population[2] is None


LAUNCHER_APP = """
import os, signal, time
import hydra
from hydra.core.hydra_config import HydraConfig

@hydra.main(version_base="1.3", config_path=None, config_name=None)
def main(cfg):
    out = HydraConfig.get().runtime.output_dir
    if cfg.job == 1:
        os.kill(os.getpid(), signal.SIGKILL)  # dies without a record, as an out-of-memory kill would
    time.sleep(1.0)  # still running when job 1 dies
    open(os.path.join(out, "done"), "w").write(str(os.getpid()))

if __name__ == "__main__":
    main()
"""


def test_population_launcher_runs_jobs_at_once_and_records_a_killed_one(tmp_path):
    app = tmp_path / "app.py"
    app.write_text(LAUNCHER_APP)
    sweep = tmp_path / "sweep"
    env = dict(os.environ, PYTHONPATH=f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    done = subprocess.run([sys.executable, str(app), "-m", "+job=0,1,2", "hydra/launcher=population",
                           f"hydra.sweep.dir={sweep}"], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert re.search(r"job 1 \(pid \d+\) killed by SIGKILL without a record of its own; the others go on",
                     done.stdout), done.stdout
    assert (sweep / "0" / "done").exists() and (sweep / "2" / "done").exists()  # the others ran to their end
    record = json.loads((sweep / "1" / "job_result.json").read_text())
    assert record["status"] == "failed" and record["error"] == "the job's process was killed by SIGKILL"
    starts = [line for line in done.stdout.splitlines() if " started, pid " in line]
    assert len(starts) == 3 and done.stdout.index("job 2 [") < done.stdout.index("job 0 ok")  # all at once


# -- a population ---------------------------------------------------------------------------------------------------
def _kill_learner_2_after_its_first_record(args: list[str], workspace: Path) -> tuple[str, dict, int | None, int]:
    """Run the population command `args`, SIGKILL learner 2 once its first workspace record exists, wait for the
    rest; returns (output, job -> pid, the killed pid or None, exit status)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1", OMP_NUM_THREADS="1")
    proc = subprocess.Popen(args, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines, pids, killed = [], {}, None
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    deadline = time.monotonic() + 600
    while proc.poll() is None and time.monotonic() < deadline:
        for line in list(lines):
            match = re.search(r"job (\d) \[.*\] started, pid (\d+)", line)
            if match:
                pids.setdefault(int(match.group(1)), int(match.group(2)))
        if killed is None and 2 in pids and (workspace / "002" / "000001.yaml").exists():
            os.kill(pids[2], signal.SIGKILL)
            killed = pids[2]
        time.sleep(0.2)
    if proc.poll() is None:
        proc.kill()
    proc.wait()
    reader.join(timeout=10)
    return "".join(lines), pids, killed, proc.returncode


def test_cartpole_population_exchanges_weights_and_survives_a_killed_learner(tmp_path):
    """3 Cartpole learners at once (the population launcher); learner 2 is killed (SIGKILL) after its first PBT
    checkpoint: the others go on, the death is recorded, the launcher starts it again (restarts=1) and it resumes
    from its workspace record. Weights change hands at least once; every learner ends at or above the worst start."""
    sweep = tmp_path / "sweep"
    args = [sys.executable, "train.py", "-m", "pbt=pbt_default", "pbt.num_policies=3", "pbt.policy_idx=0,1,2",
            "task=Cartpole", "num_envs=16", "max_iterations=16", "sim_device=cpu", "rl_device=cpu", "headless=True",
            "pbt.interval_steps=1024", "pbt.start_after=0", "pbt.initial_delay=0", "pbt.mutation_rate=1",
            "pbt.replace_threshold_frac_std=0", "pbt.replace_threshold_frac_absolute=0",
            "+train.params.config.games_to_track=16", "hydra.launcher.restarts=1", f"hydra.sweep.dir={sweep}",
            "seed=42"]  # one seed pinned for all (the weight exchange is this test's subject; the next one's: seeds)
    workspace = sweep / "pbt_workspace"
    out, pids, killed, returncode = _kill_learner_2_after_its_first_record(args, workspace)
    assert killed is not None, out
    assert returncode == 0, out
    assert f"job 2 (pid {killed}) killed by SIGKILL without a record of its own; the others go on" in out
    assert "job 2 [" in out and "started (attempt 2)" in out

    records = {r["job"]: r for r in (json.loads(p.read_text()) for p in sweep.glob("*/job_result.json"))}
    assert [records[j]["status"] for j in range(3)] == ["ok", "ok", "ok"]
    assert records[0]["pid"] == pids[0] and records[1]["pid"] == pids[1]  # never restarted: ran through the kill

    learners = read_population(str(workspace))
    events = {lr.policy: [e["event"] for e in lr.events] for lr in learners}
    assert "died" in events[2] and events[2][events[2].index("died") + 1] == "resume", events
    assert all(e[-1] == "finished" for e in events.values()), events
    replaced = [e for lr in learners for e in lr.events if e["event"] == "replace"]
    assert replaced, events  # weights changed hands at least once
    for event in replaced:
        run_dir = Path(event["run_dir"])
        assert (run_dir / "pbt" / f"restart_{event['iteration']:06d}.pth").exists()
    worst_start = min(lr.curve[0][1] for lr in learners)
    for lr in learners:
        assert lr.final >= worst_start, (lr.policy, lr.curve)
        # The run dir's metrics.jsonl goes on across restarts: one line per epoch, in order, frames increasing.
        rows = [json.loads(line) for line in Path(lr.run_dir, "metrics.jsonl").read_text().splitlines()]
        epochs = [row["epoch"] for row in rows]
        if lr.policy != 2:  # the killed learner repeats the epochs after its last workspace checkpoint
            assert epochs == list(range(1, 17)), (lr.policy, epochs)
        assert epochs[-1] == 16
        assert all(b["frame"] > a["frame"] for a, b in zip(rows, rows[1:]) if b["epoch"] > a["epoch"])
        if lr.policy != 2:  # training time goes on across in-process restarts too (it does not restart at 0)
            assert all(b["time"] >= a["time"] for a, b in zip(rows, rows[1:])), (lr.policy, [r["time"] for r in rows])
    summary = (workspace / "summary.md").read_text()
    assert "| replace |" in summary and "| died |" in summary
    assert (workspace / "population.png").stat().st_size > 0
    assert math.isfinite(records[0]["final_reward"])


def _population(sweep: Path, *extra: str) -> list[str]:
    return [sys.executable, "train.py", "-m", "pbt=pbt_default", "pbt.num_policies=3", "pbt.policy_idx=0,1,2",
            "task=Cartpole", "num_envs=16", "max_iterations=16", "sim_device=cpu", "rl_device=cpu", "headless=True",
            "pbt.interval_steps=1024", "pbt.start_after=0", "pbt.initial_delay=0",
            "+train.params.config.games_to_track=16", f"hydra.sweep.dir={sweep}", *extra]


def test_learners_differ_and_one_restarted_by_hand_stays_in_the_population_record(tmp_path):
    """#37: with the default seed, three learners log three different objective curves (each trains with seed + its
    index); learner 2, killed after its first record and started again with the command the population summary
    prints, resumes, keeps writing workspace records, and the summary counts them: its env steps past its death, the
    death at the env steps it had reached, and its initial mutations."""
    sweep = tmp_path / "sweep"
    env = dict(os.environ, PYTHONUNBUFFERED="1", OMP_NUM_THREADS="1")
    workspace = sweep / "pbt_workspace"
    out, _, killed, _ = _kill_learner_2_after_its_first_record(_population(sweep, "pbt.mutation_rate=0"), workspace)
    assert killed is not None, out
    logs = {i: next(sweep.glob(f"{i}_*/train.log")).read_text() for i in range(3)}
    assert "trains with seed 43" in logs[1] and "trains with seed 44" in logs[2], logs[1][-2000:]  # 42 + the index

    learners = {lr.policy: lr for lr in read_population(str(workspace))}
    curves = [tuple(v for _, v in learners[i].curve) for i in range(3)]
    assert len(set(curves)) == 3, curves  # no mutation drawn (mutation_rate=0), yet three different learners
    died = [e for e in learners[2].events if e["event"] == "died"]
    assert died and died[0]["frame"] >= 1024, learners[2].events  # at the env steps it had reached, not 0
    summary = (workspace / "summary.md").read_text()
    command = re.search(r"- learner 2: `(.+)`", summary).group(1)

    done = subprocess.run(command, shell=True, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert "pbt: learner 2 resumes from its workspace record" in done.stdout
    assert "objective not known yet" not in done.stdout  # the resumed weights carry the objective they earned
    from isaacgym_envs.pbt.summary import write_summary

    _, after = write_summary(str(workspace))
    learner = {lr.policy: lr for lr in after}[2]
    assert learner.status == "finished", learner.events
    assert learner.env_steps > died[0]["frame"], (learner.env_steps, died)
    records = sorted(p.name for p in (workspace / "002").glob("*.yaml"))
    iterations_after = [e["iteration"] for e in learner.events[learner.events.index(died[0]):] if "iteration" in e]
    assert max(iterations_after) > 1, (records, learner.events)  # it kept writing records after its restart
    row = next(line for line in (workspace / "summary.md").read_text().splitlines() if line.startswith("| 2 |"))
    assert f"| {learner.env_steps:,} |" in row, row


def test_initial_mutations_are_counted_in_the_population_summary(tmp_path):
    from isaacgym_envs.pbt.summary import LearnerSummary

    learner = LearnerSummary(policy=0, events=[
        {"event": "start", "params": {"a": 2.0, "b": 1.0, "c": 3}, "previous_params": {"a": 1.0, "b": 1.0, "c": 4}},
        {"event": "mutate", "params": {"a": 2.5, "b": 1.0, "c": 3}, "previous_params": {"a": 2.0, "b": 1.0, "c": 3}},
        {"event": "keep"}])
    assert learner.mutations == 3  # two values at the start, one at the restart


def test_a_learner_keeps_one_wandb_run_across_its_restarts(tmp_path):
    """dbg_mode: a single learner mutates at every PBT iteration and restarts in-process; its wandb run (offline
    here) goes on across the restarts instead of a new run per segment."""
    run_dir = tmp_path / "run"
    args = [sys.executable, "train.py", "pbt=pbt_default", "pbt.num_policies=1", "pbt.policy_idx=0",
            "pbt.dbg_mode=True", "task=Cartpole", "num_envs=16", "max_iterations=12", "sim_device=cpu",
            "rl_device=cpu", "headless=True", "pbt.interval_steps=512", "pbt.start_after=0", "pbt.initial_delay=0",
            f"pbt.workspace={tmp_path / 'ws'}", "wandb_activate=True", "experiment=pbt_wandb",
            f"hydra.run.dir={run_dir}", "+train.params.config.games_to_track=16"]
    env = dict(os.environ, WANDB_MODE="offline", OMP_NUM_THREADS="1", PYTHONUNBUFFERED="1")
    done = subprocess.run(args, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert done.stdout.count("pbt: learner 0 restarts from") >= 2, done.stdout[-3000:]
    assert len(list((run_dir / "wandb").glob("offline-run-*"))) == 1
