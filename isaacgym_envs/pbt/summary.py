"""The population summary: per learner, its objective against env steps with its PBT events marked.

Read from the workspace (each learner's events.jsonl, which names its run dir) and the learners' metrics.jsonl
(`pbt/objective` each epoch), so it works for a population that is still running, finished or partly dead.
Written by the population launcher when a multirun ends; `python -m isaacgym_envs.pbt.summary WORKSPACE` writes
it at any time. Files: <workspace>/summary.md, <workspace>/population.png.
"""

from __future__ import annotations

import json
import os
import shlex
import sys
from dataclasses import dataclass, field
from typing import Any

import yaml

from isaacgym_envs.pbt import workspace as ws
from isaacgym_envs.run_dirs import write_text_atomic
from isaacgym_envs.sweep import save_curves

SUMMARY_MD, PLOT = "summary.md", "population.png"
OBJECTIVE = "pbt/objective"
ENDS = ("finished", "failed", "died")


@dataclass
class LearnerSummary:
    policy: int
    run_dir: str = ""
    curve: list[tuple[int, float]] = field(default_factory=list)  # (env steps, objective) per epoch that knew it
    events: list[dict[str, Any]] = field(default_factory=list)
    env_steps: int = 0  # at its last epoch, whether or not that epoch knew the objective

    @property
    def mutations(self) -> int:
        """Hyperparameters it changed: at its start (IsaacGymEnvs' initial mutation) and at each restart."""
        return sum(_changed(e.get("previous_params"), e.get("params")) for e in self.events
                   if e.get("event") in ("start", "mutate", "replace"))

    @property
    def status(self) -> str:
        ends = [e["event"] for e in self.events if e.get("event") in ENDS]
        if not self.events:
            return "no events"
        return ends[-1] if ends and ends[-1] == self.events[-1]["event"] else "running"

    @property
    def start(self) -> float | None:
        return self.curve[0][1] if self.curve else None

    @property
    def final(self) -> float | None:
        return self.curve[-1][1] if self.curve else None

    @property
    def best(self) -> float | None:
        return max(v for _, v in self.curve) if self.curve else None

    def count(self, *names: str) -> int:
        return sum(e.get("event") in names for e in self.events)

    def restart_command(self) -> str | None:
        """The command that starts this learner again in its run dir (it resumes from its newest workspace
        checkpoint), from the overrides Hydra recorded there."""
        overrides = ws.job_overrides(self.run_dir)
        if overrides is None:
            return None
        overrides = [o for o in overrides if not o.startswith("hydra.run.dir=")]
        return shlex.join(["python", "train.py", *overrides, f'hydra.run.dir="{self.run_dir}"'])  # "": = in names


def _changed(before: dict | None, after: dict | None) -> int:
    if not before or not after:
        return 0
    return sum(before.get(key) != value for key, value in after.items())


def objective_curve(run_dir: str) -> tuple[list[tuple[int, float]], int]:
    """(env steps, objective) per epoch, and the env steps at the end of the last epoch. A row's `frame` counts the
    env steps before its epoch (rl_games' x axis); the objective is the one at the epoch's end, so it is placed one
    epoch later, where the PBT events are."""
    curve, frames = [], []
    try:
        with open(os.path.join(run_dir, "metrics.jsonl")) as f:
            for line in f:
                try:
                    row = json.loads(line)
                except ValueError:
                    continue
                frames.append(int(row["frame"]))
                if OBJECTIVE in row:
                    curve.append((int(row["frame"]), float(row[OBJECTIVE])))
    except OSError:
        pass
    steps = sorted(b - a for a, b in zip(frames, frames[1:]) if b > a)
    epoch = steps[len(steps) // 2] if steps else 0
    return [(frame + epoch, value) for frame, value in curve], (max(frames) + epoch if frames else 0)


def read_population(workspace: str) -> list[LearnerSummary]:
    """Every learner that has a folder in the workspace, in index order."""
    learners = []
    names = sorted(n for n in os.listdir(workspace) if n.isdigit()) if os.path.isdir(workspace) else []
    for name in names:
        learner = LearnerSummary(policy=int(name), events=ws.read_events(workspace, int(name)))
        dirs = [e["run_dir"] for e in learner.events if e.get("run_dir")]
        if dirs:
            learner.run_dir = dirs[-1]
            learner.curve, learner.env_steps = objective_curve(learner.run_dir)
        learners.append(learner)
    return learners


def _fmt(value: float | None) -> str:
    return "n/a" if value is None else f"{value:,.3f}"


def markdown(workspace: str, learners: list[LearnerSummary]) -> str:
    lines = [f"# Population summary: {workspace}", ""]
    starts = [lr.start for lr in learners if lr.start is not None]
    dead = [lr for lr in learners if lr.status in ("failed", "died")]
    lines.append(f"{len(learners)} learners: " + ", ".join(
        f"{sum(lr.status == s for lr in learners)} {s}" for s in ("finished", "running", "failed", "died")
        if any(lr.status == s for lr in learners)) + ".")
    if starts:
        lines.append(f"Worst start objective: {min(starts):,.3f}; best final: "
                     f"{max(lr.final for lr in learners if lr.final is not None):,.3f}.")
    lines += ["", "| learner | status | start objective | final objective | best | env steps | mutated values | "
              "replaced (from) | run dir |", "|---:|---|---:|---:|---:|---:|---:|---|---|"]
    for lr in learners:
        sources = [str(e["source"]) for e in lr.events if e.get("event") == "replace"]
        lines.append(f"| {lr.policy} | {lr.status} | {_fmt(lr.start)} | {_fmt(lr.final)} | {_fmt(lr.best)} | "
                     f"{lr.env_steps:,} | {lr.mutations} | {len(sources)}"
                     + (f" ({', '.join(sources)})" if sources else "") + f" | {lr.run_dir} |")
    events = sorted((e for lr in learners for e in lr.events if e.get("event") in ("mutate", "replace", *ENDS)),
                    key=lambda e: e.get("time", 0))
    if events:
        lines += ["", "## Events", "", "| env steps | learner | event | from | objective | detail |",
                  "|---:|---:|---|---:|---:|---|"]
        for e in events:
            detail = e.get("reason") or e.get("error") or ""
            lines.append(f"| {e.get('frame', 0) or 0:,} | {e['policy']} | {e['event']} | {e.get('source', '')} | "
                         f"{_fmt(e.get('objective'))} | {detail.replace('|', '/')} |")
    if dead:
        lines += ["", "## Restarting a learner that died", "",
                  "Each resumes from its newest workspace checkpoint, in its own run dir:", ""]
        for lr in dead:
            command = lr.restart_command()
            lines.append(f"- learner {lr.policy}: " + (f"`{command}`" if command else "(no .hydra/overrides.yaml in "
                                                                                    "its run dir)"))
    return "\n".join(lines) + "\n"


def plot(learners: list[LearnerSummary], path: str, title: str) -> bool:
    """Objective against env steps per learner; ^ mutation, * replacement (weights from another), x death."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        print("note: no population plot: matplotlib is not installed")
        return False
    fig = Figure(figsize=(9, 5), dpi=100, layout="constrained")
    ax = fig.subplots()
    marks = {"mutate": ("^", "mutation"), "replace": ("*", "replaced (new weights)"), "died": ("x", "died"),
             "failed": ("x", "failed")}
    labelled: set[str] = set()
    for lr in learners:
        if not lr.curve:
            continue
        frames, values = zip(*lr.curve)
        (line,) = ax.plot(frames, values, label=f"learner {lr.policy}")
        for e in lr.events:
            if e.get("event") not in marks:
                continue
            marker, label = marks[e["event"]]
            x = e.get("frame") or frames[-1]
            y = e.get("objective") if e.get("objective") is not None else values[-1]
            ax.plot([x], [y], marker=marker, color=line.get_color(), markersize=11 if marker == "*" else 8,
                    markeredgecolor="black", linestyle="none", label=None if label in labelled else label)
            labelled.add(label)
    save_curves(fig, ax, path, "objective (true_objective, else mean episode reward)", title,
                "no learner logged an objective yet")
    return True


def write_summary(workspace: str) -> tuple[str, list[LearnerSummary]]:
    """Write summary.md and population.png into `workspace`; returns the markdown and the learners."""
    learners = read_population(workspace)
    text = markdown(workspace, learners)
    write_text_atomic(os.path.join(workspace, SUMMARY_MD), text)
    plot(learners, os.path.join(workspace, PLOT), title=os.path.basename(os.path.normpath(workspace)))
    return text, learners


def find_workspace(path: str) -> str | None:
    """`path` if it is a workspace; for a learner's run dir (or a sweep dir), the workspace its config.yaml names."""
    if any(n.isdigit() for n in os.listdir(path)) and not os.path.exists(os.path.join(path, "config.yaml")):
        return path
    configs = [os.path.join(path, "config.yaml")] + sorted(
        os.path.join(path, n, "config.yaml") for n in os.listdir(path) if os.path.isdir(os.path.join(path, n)))
    for config in configs:
        try:
            with open(config) as f:
                pbt = (yaml.safe_load(f) or {}).get("pbt") or {}
        except (OSError, yaml.YAMLError):
            continue
        if pbt.get("enabled"):
            return ws.workspace_dir(str(pbt["workspace"]), os.path.dirname(config))
    return None


if __name__ == "__main__":
    found = find_workspace(sys.argv[1]) if len(sys.argv) == 2 and os.path.isdir(sys.argv[1]) else None
    if found is None:
        print("usage: python -m isaacgym_envs.pbt.summary PATH: a PBT workspace, or a learner's run dir or a sweep "
              "dir of a population (their config.yaml names the workspace)", file=sys.stderr)
        sys.exit(2)
    summary, _ = write_summary(found)
    print(summary)
    print(f"summary: {os.path.join(found, SUMMARY_MD)}, {os.path.join(found, PLOT)}")
