"""The folder a population shares (`pbt.workspace`): each learner's checkpoints and its log of PBT events.

    <workspace>/<idx:03d>/<iteration:06d>.pth    the learner's weights at that PBT iteration (rl_games full state)
    <workspace>/<idx:03d>/<iteration:06d>.yaml   what the others read: objective, env steps, hyperparameters, paths
    <workspace>/<idx:03d>/events.jsonl           one line per start, PBT decision, restart, end or death
    <workspace>/summary.md, population.png       the population summary (isaacgym_envs.pbt.summary)

Every file is written to a temporary name in its folder and renamed, the .pth before its .yaml: a learner lists
only .yaml files, so it never sees a checkpoint that is still being written, on a local disk or a shared filesystem
(rename is atomic within a folder on both). Events are appended one whole line at a time by their one writer.
IsaacGymEnvs' layout (isaacgymenvs/pbt/pbt.py) with the same file names; events.jsonl is ours.
"""

from __future__ import annotations

import json
import os
import re
import sys
import time
from typing import Any

import yaml

from isaacgym_envs.run_dirs import append_line, write_text_atomic

EVENTS = "events.jsonl"
_ENTRY = re.compile(r"^(\d{6,})\.yaml$")
KEEP_ITERATIONS = 20  # IsaacGymEnvs: a learner deletes its files this many iterations older than the population's


def workspace_dir(workspace: str, run_dir: str) -> str:
    """`pbt.workspace` as a folder: absolute as given; relative inside the run dir's parent (IsaacGymEnvs puts it in
    rl_games' train_dir, which here is that parent: runs/ for single runs, the sweep dir for a multirun)."""
    if os.path.isabs(workspace):
        return workspace
    return os.path.join(os.path.dirname(os.path.abspath(run_dir)), workspace)


def policy_dir(workspace: str, policy_idx: int) -> str:
    return os.path.join(workspace, f"{policy_idx:03d}")


def checkpoint_path(workspace: str, policy_idx: int, iteration: int) -> str:
    return os.path.join(policy_dir(workspace, policy_idx), f"{iteration:06d}.pth")


def write_entry(workspace: str, policy_idx: int, iteration: int, entry: dict[str, Any]) -> str:
    """Publish a learner's checkpoint record (its .pth must already be in place); returns the .yaml path."""
    path = os.path.join(policy_dir(workspace, policy_idx), f"{iteration:06d}.yaml")
    write_text_atomic(path, yaml.safe_dump(entry, sort_keys=False))
    return path


def _iterations(folder: str) -> list[int]:
    try:
        names = os.listdir(folder)
    except OSError:
        return []
    return sorted((int(m.group(1)) for m in map(_ENTRY.match, names) if m), reverse=True)


def read_entry(workspace: str, policy_idx: int, max_iteration: int | None = None) -> dict[str, Any] | None:
    """The newest readable record of learner `policy_idx` at iteration <= `max_iteration` (any, if None)."""
    folder = policy_dir(workspace, policy_idx)
    for iteration in _iterations(folder):
        if max_iteration is not None and iteration > max_iteration:
            continue
        try:
            with open(os.path.join(folder, f"{iteration:06d}.yaml")) as f:
                entry = yaml.safe_load(f)
        except (OSError, yaml.YAMLError):  # deleted by its owner's cleanup meanwhile: take the next older one
            continue
        if isinstance(entry, dict) and "true_objective" in entry:
            return entry
    return None


def read_population(workspace: str, num_policies: int, max_iteration: int) -> dict[int, dict[str, Any] | None]:
    """Each learner's newest record at an iteration <= `max_iteration`: compare only with equal or less experience."""
    return {idx: read_entry(workspace, idx, max_iteration) for idx in range(num_policies)}


def cleanup(workspace: str, policy_idx: int, population: dict[int, dict[str, Any] | None]) -> None:
    """Delete this learner's files more than KEEP_ITERATIONS older than the oldest record the population has
    (IsaacGymEnvs' rule); errors are ignored (another learner may be reading, the next cleanup retries)."""
    oldest = min((entry["iteration"] if entry else 0) for entry in population.values())
    folder = policy_dir(workspace, policy_idx)
    for iteration in _iterations(folder)[1:]:  # never the newest
        if iteration <= oldest - KEEP_ITERATIONS:
            for suffix in (".yaml", ".pth"):  # the record first: nobody starts to read a checkpoint without it
                try:
                    os.remove(os.path.join(folder, f"{iteration:06d}{suffix}"))
                except OSError:
                    pass


def append_event(workspace: str, policy_idx: int, event: dict[str, Any]) -> None:
    """One line in the learner's events.jsonl: {"event": ..., "time": unix s, "policy": idx, ...}."""
    folder = policy_dir(workspace, policy_idx)
    os.makedirs(folder, exist_ok=True)
    line = {"event": event.get("event"), "time": round(time.time(), 3), "policy": policy_idx,
            **{k: v for k, v in event.items() if k != "event"}}
    append_line(os.path.join(folder, EVENTS), json.dumps(line))


def read_events(workspace: str, policy_idx: int) -> list[dict[str, Any]]:
    events = []
    try:
        with open(os.path.join(policy_dir(workspace, policy_idx), EVENTS)) as f:
            for number, line in enumerate(f, 1):
                try:
                    events.append(json.loads(line))
                except ValueError:
                    print(f"warning: {f.name}:{number} is not a JSON line; skipped", file=sys.stderr)
    except OSError:
        pass
    return events


def job_overrides(run_dir: str) -> list[str] | None:
    """The command-line overrides Hydra recorded for the job in `run_dir` (<run_dir>/.hydra/overrides.yaml); None
    if there is no readable record (a run not started by Hydra, or its folder gone)."""
    try:
        with open(os.path.join(run_dir, ".hydra", "overrides.yaml")) as f:
            return [str(o) for o in yaml.safe_load(f) or []]
    except (OSError, yaml.YAMLError):
        return None
