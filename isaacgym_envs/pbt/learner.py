"""One learner of a population: IsaacGymEnvs' `PbtAlgoObserver` (isaacgymenvs/pbt/pbt.py, Copyright (c) 2018-2023
NVIDIA Corporation, BSD-3-Clause), whose decision rules `choose` follows line for line.

Every `pbt.interval_steps` env steps the learner saves its weights and objective into the workspace, reads the
others' newest records at equal or less experience, and, when it is among the worst and clearly behind, takes the
weights of one of the best (else keeps its own) and mutates its hyperparameters. It then restarts: IsaacGymEnvs
re-executes the process; here `launch.run` builds the task and the agent again in the same process, from a copy of
the chosen checkpoint (with this learner's env steps and epoch written into it) and the new hyperparameters. So the
run dir, its metrics.jsonl (one line per epoch, on across restarts), its checkpoints and its seed stay the learner's.

Differences from IsaacGymEnvs, each on purpose: the objective is read once per epoch (not per step: the rollout
stays free of host syncs); there is no 30-second wall-clock wait before the first iteration; mutations draw from a
generator seeded by (seed, policy_idx, iteration), so each learner mutates differently yet repeatably; a learner
started again resumes from its own newest workspace checkpoint (so a dead learner can be restarted).
"""

from __future__ import annotations

import math
import os
import random
import shutil
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from isaacgym_envs.config import PbtConfig, ValidatedConfig, validate_config
from isaacgym_envs.pbt import workspace as ws
from isaacgym_envs.pbt.mutation import mutate

UNKNOWN = -1e9  # IsaacGymEnvs' _UNINITIALIZED_VALUE: the objective of a learner with no record yet


def learner_seed(seed: int, policy_idx: int, pinned: bool) -> int:
    """Learner `policy_idx`'s seed: `seed + policy_idx`, so that learners which draw no initial mutation do not
    train as exact copies (IsaacGymEnvs' population launch gives each its own seed too). A seed given on the command
    line (`pinned`) is used as given; -1 stays -1 (each learner then draws its own)."""
    if pinned or seed == -1:
        return seed
    print(f"pbt: learner {policy_idx} trains with seed {seed + policy_idx} (seed {seed} + pbt.policy_idx; a seed= "
          f"on the command line is used as given)")
    return seed + policy_idx


def seed_on_command_line(run_dir: str) -> bool:
    """Whether this job's command line set `seed` (Hydra's record of it in <run_dir>/.hydra/overrides.yaml)."""
    return any(o.lstrip("+~").startswith("seed=") for o in ws.job_overrides(run_dir) or [])


class PbtRestart(Exception):
    """Raised at the end of an epoch: train on from `checkpoint` with `config` (the mutated hyperparameters)."""

    def __init__(self, config: ValidatedConfig, checkpoint: str) -> None:
        super().__init__(checkpoint)
        self.config = config
        self.checkpoint = checkpoint


@dataclass
class Decision:
    action: str  # "keep" (train on unchanged), "mutate" (own weights, new hyperparameters), "replace" (source's)
    source: int  # the learner whose weights come next (this one unless "replace")
    reason: str


def choose(policy_idx: int, objectives: Sequence[float | None], own_objective: float,
           best_in_iteration: float | None, pbt: PbtConfig, rng: random.Random) -> Decision:
    """IsaacGymEnvs' replacement rule, given each learner's objective at equal or less experience (None: no record).

    Keep unless this learner is among the worst ceil(replace_fraction_worst x N), its best objective of this
    iteration is below all of the best ceil(replace_fraction_best x N), and more than max(2, N // 2) learners have a
    record. Then a candidate is drawn from the best: it replaces this learner's weights if it leads by more than
    replace_threshold_frac_std x std (the population's, without its worst 20%) and by more than
    replace_threshold_frac_absolute x |its objective|; otherwise the learner keeps its weights and only mutates.
    """
    n = len(objectives)
    values = [UNKNOWN if o is None else o for o in objectives]
    ranked = sorted(zip(values, range(n)), reverse=True)
    sorted_objectives = [o for o, _ in ranked]
    order = [p for _, p in ranked]
    known = [o for o in sorted_objectives if o > UNKNOWN]
    best_policies = order[:math.ceil(pbt.replace_fraction_best * n)]
    worst_policies = order[-math.ceil(pbt.replace_fraction_worst * n):]
    if policy_idx not in worst_policies and not pbt.dbg_mode:
        return Decision("keep", policy_idx, f"not among the worst {worst_policies}")
    top = sorted_objectives[:len(best_policies)]
    if best_in_iteration is not None and not pbt.dbg_mode and best_in_iteration >= min(top):
        return Decision("keep", policy_idx, f"best objective this iteration {best_in_iteration:.4g} reaches the "
                                            f"best learners' {min(top):.4g}")
    if len(known) <= max(2, n // 2) and not pbt.dbg_mode:
        return Decision("keep", policy_idx, f"only {len(known)} of {n} learners have a record")
    candidate = rng.choice(best_policies)
    delta = values[candidate] - own_objective
    outliers = math.floor(0.2 * len(known))
    spread = float(np.std(sorted(known)[outliers:] if len(known) > outliers else known))
    std_threshold = pbt.replace_threshold_frac_std * spread
    absolute_threshold = pbt.replace_threshold_frac_absolute * abs(values[candidate])
    if delta > std_threshold and delta > absolute_threshold:
        return Decision("replace", candidate, f"learner {candidate} leads by {delta:.4g} (thresholds: std "
                                              f"{std_threshold:.4g}, absolute {absolute_threshold:.4g})")
    return Decision("mutate", policy_idx, f"learner {candidate} leads by only {delta:.4g} (thresholds: std "
                                          f"{std_threshold:.4g}, absolute {absolute_threshold:.4g})")


def mutable_params(resolved: dict, pbt: PbtConfig) -> tuple[dict[str, Any], list[str]]:
    """The current values of the `pbt.mutation` keys this config has, and the keys it lacks (left out, as
    IsaacGymEnvs does). Strings such as "1e-4" become floats (YAML 1.1 reads them as strings)."""
    cfg = OmegaConf.create(resolved)
    found, missing = {}, []
    for key in pbt.mutation:
        value = OmegaConf.select(cfg, key, default=None)
        if value is None or isinstance(value, (dict, list)) or OmegaConf.is_config(value):
            missing.append(key)
            continue
        if isinstance(value, str):
            try:
                value = float(value)
            except ValueError:
                missing.append(key)
                continue
        found[key] = value
    return found, missing


def with_params(config: ValidatedConfig, params: dict[str, Any], checkpoint: str) -> ValidatedConfig:
    """`config` with the hyperparameters `params` (config path -> value) and `checkpoint`, validated again."""
    cfg = OmegaConf.create(config.resolved)
    for key, value in params.items():
        OmegaConf.update(cfg, key, value, merge=False)
    cfg.checkpoint = checkpoint
    return validate_config(cfg)


def _plain(value: Any) -> Any:
    """numpy / torch scalars as plain Python numbers (for YAML and JSON); NaN and inf as None (strict JSON)."""
    value = value.item() if hasattr(value, "item") else value
    return None if isinstance(value, float) and not math.isfinite(value) else value


class Learner:
    """The PBT state of one learner across its restarts; `TaskObserver` calls `epoch_scalars` and `after_epoch`."""

    def __init__(self, config: ValidatedConfig, run_dir: str) -> None:
        self.pbt = config.pbt
        self.idx = self.pbt.policy_idx
        self.run_dir = os.path.abspath(run_dir)
        self.workspace = ws.workspace_dir(self.pbt.workspace, run_dir)
        self.seed = config.top.seed
        self.task_name = config.task.name
        self.config = config
        self.params, missing = mutable_params(config.resolved, self.pbt)
        if missing:
            print(f"pbt: not mutated, absent from this config: {', '.join(missing)}")
        self.history: list[dict[str, float]] = []  # every epoch's row across restarts (for metrics.csv)
        self.restarts = 0
        self.wandb = None  # the learner's wandb logger (wandb_activate): one wandb run across all its restarts
        self._begin_segment()

    def _begin_segment(self, carried: float | None = None) -> None:
        self.iteration: int | None = None  # PBT iteration of this (re)start; set at its first epoch
        self.start_frame = 0
        # The objective the weights of this segment last earned (their workspace record's; None at a fresh start):
        # it stands until the segment measures its own, so a policy whose episodes outlast the first PBT intervals
        # (a good Cartpole's 500 steps) still takes part and keeps writing records after a restart.
        self.carried_objective = carried
        self.objective: float | None = carried
        self.best_in_iteration: float | None = None
        self._waiting: int | None = None  # the iteration whose PBT step waits for an objective (said once)

    def rng(self, what: str) -> random.Random:
        return random.Random(f"pbt/{self.seed}/{self.idx}/{what}")

    def event(self, name: str, **fields: Any) -> None:
        ws.append_event(self.workspace, self.idx, {"event": name, "run_dir": self.run_dir, **fields})

    # -- start ----------------------------------------------------------------------------------------------------
    def start(self) -> ValidatedConfig:
        """The config of the first segment: resumed from this learner's newest workspace record if it has one (a
        learner started again), else with IsaacGymEnvs' initial mutation (every learner but with its own draws)."""
        os.makedirs(ws.policy_dir(self.workspace, self.idx), exist_ok=True)
        entry = ws.read_entry(self.workspace, self.idx)
        if entry is not None and not self.config.top.checkpoint:
            checkpoint = self._copy_checkpoint(entry["checkpoint"], None, f"resume_{entry['iteration']:06d}")
            if checkpoint is not None:
                self.params = dict(entry["params"])
                self._begin_segment(carried=entry.get("true_objective"))
                print(f"pbt: learner {self.idx} resumes from its workspace record {entry['iteration']:06d}.yaml "
                      f"({entry['frame']:,} env steps; a new pbt.workspace starts afresh)")
                self.event("resume", frame=entry["frame"], iteration=entry["iteration"], params=self.params)
                self.config = with_params(self.config, self.params, checkpoint)
                return self.config
        base = self.params
        self.params = mutate(base, self.pbt.mutation, self.pbt.mutation_rate, self.pbt.change_min,
                             self.pbt.change_max, rng=self.rng("start"))
        self.event("start", frame=0, params=self.params, previous_params=base, workspace=self.workspace)
        print(f"pbt: learner {self.idx} of {self.pbt.num_policies}, workspace {self.workspace}")
        self.config = with_params(self.config, self.params, self.config.top.checkpoint)
        return self.config

    # -- every epoch ----------------------------------------------------------------------------------------------
    def epoch_scalars(self, algo) -> dict[str, float]:
        """This epoch's objective: the task's true_objective (mean over envs of each one's last finished episode,
        once every env has finished one), else the mean episode reward once rl_games tracks `games_to_track`
        episodes (IsaacGymEnvs' rule). Logged as `pbt/objective` when known."""
        tracker = getattr(algo.vec_env, "true_objective", None)
        if tracker is not None:
            measured = tracker.mean()
        elif algo.game_rewards.current_size >= algo.games_to_track:
            measured = float(algo.game_rewards.get_mean()[0])
        else:
            measured = None
        if measured is not None:
            self.carried_objective = None  # measured from now on
        self.objective = measured if measured is not None else self.carried_objective
        if measured is None:
            return {}
        if self.best_in_iteration is None or self.objective > self.best_in_iteration:
            self.best_in_iteration = self.objective
        return {"pbt/objective": self.objective}

    def after_epoch(self, algo) -> None:
        """The PBT step at an iteration boundary; raises PbtRestart when the learner is to restart."""
        frame = int(algo.frame)
        if self.iteration is None:
            self.start_frame = frame - int(algo.curr_frames)
            self.iteration = self.start_frame // self.pbt.interval_steps
        iteration = frame // self.pbt.interval_steps
        last_epoch = 0 < algo.max_epochs <= algo.epoch_num or 0 < algo.max_frames <= frame
        if iteration <= self.iteration or last_epoch:  # the run ends now: nothing to restart
            return
        if self.objective is None:
            if self._waiting != iteration:
                print(f"pbt: learner {self.idx}: objective not known yet (fewer than games_to_track finished "
                      f"episodes since it started); the PBT step waits for it")
                self._waiting = iteration
            return
        best_in_iteration, self.best_in_iteration = self.best_in_iteration, None
        self.iteration = iteration
        entry = self._save(algo, iteration)
        population = ws.read_population(self.workspace, self.pbt.num_policies, iteration)
        population[self.idx] = entry
        ws.cleanup(self.workspace, self.idx, population)
        objectives = [e["true_objective"] if e else None for e in population.values()]
        record = {"frame": frame, "iteration": iteration, "objective": self.objective, "objectives": objectives}
        if frame - self.start_frame < self.pbt.start_after or frame < self.pbt.initial_delay:
            self.event("keep", **record, reason="start_after / initial_delay not reached")
            return
        rng = self.rng(f"iteration{iteration}")
        decision = choose(self.idx, objectives, self.objective, best_in_iteration, self.pbt, rng)
        print(f"pbt: learner {self.idx} at {frame:,} env steps, objective {self.objective:.4g}: {decision.action} "
              f"({decision.reason})")
        if decision.action == "keep":
            self.event("keep", **record, reason=decision.reason)
            return
        source = population[decision.source]
        base = source["params"] if rng.random() < 0.5 else self.params
        params = mutate(base, self.pbt.mutation, self.pbt.mutation_rate, self.pbt.change_min, self.pbt.change_max,
                        rng=rng)
        checkpoint = self._copy_checkpoint(source["checkpoint"], algo, f"restart_{iteration:06d}")
        if checkpoint is None:
            self.event("keep", **record, reason=f"could not read learner {decision.source}'s checkpoint")
            return
        self.event(decision.action, **record, source=decision.source, source_objective=source["true_objective"],
                   reason=decision.reason, params=params, previous_params=self.params)
        self.params = params
        self.restarts += 1
        # The weights it restarts with: its own (mutate) or the source's (replace), with the objective they earned.
        self._begin_segment(carried=self.objective if decision.action == "mutate" else source["true_objective"])
        raise PbtRestart(with_params(self.config, params, checkpoint), checkpoint)

    def finished(self, result: Any) -> None:
        self.event("finished", frame=int(self.history[-1]["frame"]) if self.history else 0,
                   objective=self.objective, final_reward=_plain(getattr(result, "final_reward", None)))

    def failed(self, error: BaseException) -> None:
        lines = str(error).strip().splitlines()
        self.event("failed", error=f"{type(error).__name__}: {lines[0] if lines else ''}")

    # -- files ------------------------------------------------------------------------------------------------------
    def _save(self, algo, iteration: int) -> dict[str, Any]:
        """The weights, then the record that points to them (IsaacGymEnvs' fields), both atomically."""
        from isaacgym_envs.checkpoints import task_identity
        from isaacgym_envs.rl.checkpoints import atomic_torch_save

        path = ws.checkpoint_path(self.workspace, self.idx, iteration)
        state = algo.get_full_state_weights()
        task = algo.vec_env.task
        state["task_info"] = task_identity(task)
        atomic_torch_save(state, path)
        entry = {"iteration": iteration, "true_objective": float(self.objective), "frame": int(algo.frame),
                 "params": {k: _plain(v) for k, v in self.params.items()}, "checkpoint": path,
                 "experiment_name": os.path.basename(self.run_dir), "run_dir": self.run_dir, "policy": self.idx}
        entry["pbt_checkpoint"] = ws.write_entry(self.workspace, self.idx, iteration, entry)
        return entry

    def _copy_checkpoint(self, source: str, algo, name: str) -> str | None:
        """Copy `source` into <run_dir>/pbt/<name>.pth (its owner may delete it while we restart); with `algo`, write
        this learner's env steps, epoch and best reward into it, so its count of experience goes on. None if the
        source is gone or unreadable (IsaacGymEnvs then abandons the restart too)."""
        import torch

        from isaacgym_envs.rl.checkpoints import atomic_torch_save

        target = os.path.join(self.run_dir, "pbt", f"{name}.pth")
        os.makedirs(os.path.dirname(target), exist_ok=True)
        try:
            with tempfile.TemporaryDirectory(dir=os.path.dirname(target)) as tmp:
                local = shutil.copy(source, os.path.join(tmp, "source.pth"))
                state = torch.load(local, map_location="cpu", weights_only=False)
        except Exception as error:  # deleted meanwhile, or truncated by a crash of a foreign writer
            print(f"pbt: learner {self.idx}: cannot read {source} ({type(error).__name__}); no restart")
            return None
        if algo is not None:
            state["pbt_history"] = [*state.get("pbt_history", []), (self.idx, int(algo.frame), self.objective)]
            state["frame"], state["epoch"] = int(algo.frame), int(algo.epoch_num)
            state["last_mean_rewards"] = algo.last_mean_rewards
        atomic_torch_save(state, target)
        return target
