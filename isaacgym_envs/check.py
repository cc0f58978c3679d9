"""Pre-flight check of a task setup: `python -m isaacgym_envs.check task=Humanoid num_envs=4096 [check_seconds=5]`.

Validates the composed config, builds the env on the resolved device, steps it with random actions for a few
seconds and prints the effective time steps, the measured env steps/s, GPU memory, contact/constraint buffer use and
overflow counts, then `OK` (exit 0) or the list of problems (exit 1).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import torch

from isaacgym_envs.memory import format_gib
from isaacgym_envs.utils.errors import ConfigError

DEFAULT_SECONDS = 3.0
WARMUP_STEPS = 5  # eager steps before timing (kernel loading; the whole-step CUDA graph is captured after 3)
NEAR_FULL = 0.8  # buffer use above this fraction of capacity is reported as a warning


@dataclass
class CheckReport:
    lines: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    env_steps_per_s: float = math.nan

    @property
    def ok(self) -> bool:
        return not self.problems

    def text(self) -> str:
        out = list(self.lines)
        out += [f"  warning: {w}" for w in self.warnings]
        if self.ok:
            out.append("OK")
        else:
            out.append(f"PROBLEMS ({len(self.problems)}):")
            out += [f"  - {p}" for p in self.problems]
        return "\n".join(out)


def _synchronize(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize(device)


def run_check(overrides: list[str], seconds: float = DEFAULT_SECONDS) -> CheckReport:
    """Compose + validate + build + step; never raises for a user mistake (it becomes a problem in the report)."""
    from isaacgym_envs.api import build_task, compose, resolve_devices

    report = CheckReport()
    try:
        config = compose(overrides)
        sim_device, rl_device = resolve_devices(config.top)
    except ConfigError as error:
        report.problems.append(f"config: {error}")
        return report
    except Exception as error:  # Hydra's own errors (unknown group option, bad override syntax)
        report.problems.append(f"config: {str(error).splitlines()[0] if str(error) else type(error).__name__}")
        return report
    task_cfg = config.task
    report.lines.append(f"check: task {task_cfg.name}, {task_cfg.env.numEnvs} envs on {sim_device} "
                        f"(rl_device {rl_device})")
    report.lines.append("  config: valid")
    physics_dt = task_cfg.sim.dt / task_cfg.sim.substeps
    control_dt = task_cfg.sim.dt * task_cfg.env.controlFrequencyInv
    report.lines.append(f"  dt: physics {physics_dt:.6g} s (sim.dt {task_cfg.sim.dt:.6g} s / {task_cfg.sim.substeps} "
                        f"substeps), control {control_dt:.6g} s (controlFrequencyInv "
                        f"{task_cfg.env.controlFrequencyInv}), episode {task_cfg.env.episodeLength * control_dt:.4g} s")

    device = torch.device(sim_device)
    cuda = device.type == "cuda"
    free_before = torch.cuda.mem_get_info(device)[0] if cuda else 0
    start = time.perf_counter()
    try:
        task = build_task(config, sim_device, rl_device, seed=config.top.seed)
    except ConfigError as error:
        report.problems.append(f"build: {error}")
        return report
    try:
        _step_and_measure(task, seconds, report, start, free_before)
    finally:
        task.close()
    return report


def _step_and_measure(task, seconds: float, report: CheckReport, start: float, free_before: int) -> None:
    import warp as wp

    device, n = task.device, task.num_envs
    generator = torch.Generator(device=device).manual_seed(0)
    warp = task.sim.engine == "warp"  # MuJoCo C has no fixed contact/constraint buffers to check
    report.lines.append(f"  physics: {'MuJoCo Warp' if warp else f'MuJoCo C, {task.sim.threads} threads'}")
    data = task.sim.data if warp else None
    # (1,) contacts detected in the last physics step, all worlds together; (N,) constraint rows of each world
    nacon = wp.to_torch(data.nacon) if warp else torch.zeros(1, dtype=torch.int32)
    nefc = wp.to_torch(data.nefc) if warp else torch.zeros(1, dtype=torch.int32)
    peak_contacts = torch.zeros((), dtype=nacon.dtype, device=device)
    peak_rows = torch.zeros((), dtype=nefc.dtype, device=device)

    def one_step() -> None:
        actions = torch.rand(n, task.num_actions, device=device, generator=generator) * 2.0 - 1.0
        task.step(actions)
        torch.maximum(peak_contacts, nacon.max(), out=peak_contacts)
        torch.maximum(peak_rows, nefc.max(), out=peak_rows)

    task.reset()
    for _ in range(WARMUP_STEPS):
        one_step()
    _synchronize(device)
    build_s = time.perf_counter() - start
    steps = 0
    timed_start = time.perf_counter()
    while time.perf_counter() - timed_start < seconds:  # the host may run ahead; the sync below settles it
        one_step()
        steps += 1
    _synchronize(device)
    elapsed = time.perf_counter() - timed_start
    report.env_steps_per_s = steps * n / elapsed
    report.lines.append(f"  build + warm-up: {build_s:.1f} s (model load, kernel compile, {WARMUP_STEPS} steps)")
    report.lines.append(f"  throughput: {report.env_steps_per_s:,.0f} env steps/s measured ({steps} control steps x "
                        f"{n} envs in {elapsed:.2f} s, random actions, step mode: {task.step_graph_mode})")
    if device.type == "cuda":
        free_after, total = torch.cuda.mem_get_info(device)
        used, allocated = free_before - free_after, torch.cuda.memory_allocated(device)
        report.lines.append(f"  GPU memory: {format_gib(used, 2)} used by the task, {format_gib(free_after, 2)} "
                            f"free of {format_gib(total, 2)} (torch allocated {format_gib(allocated, 2)})")
    else:
        report.lines.append("  GPU memory: n/a (CPU device)")

    contacts, rows = int(peak_contacts), int(peak_rows)
    naconmax, njmax = (int(data.naconmax), int(data.njmax)) if warp else (contacts, rows)
    sizes = task.sim.buffer_sizes
    if warp:
        report.lines.append(f"  contacts: peak {contacts:,} of {naconmax:,} ({100 * contacts / max(naconmax, 1):.1f}%) "
                            f"across all worlds (nconmax {sizes.nconmax} per world)")
        report.lines.append(f"  constraint rows: peak {rows:,} of {njmax:,} per world "
                            f"({100 * rows / max(njmax, 1):.1f}%) (njmax)")
    else:
        report.lines.append("  contacts, constraint rows: MuJoCo C grows its arena (no fixed buffers to fill)")
    # The task counts worlds it reset for buffer overflow or non-finite values (read before resets clear them).
    try:
        task.pop_log_scalars()
        unstable = ""
    except ConfigError as error:  # SimulationUnstable: above task.sim.max_unstable_fraction; names the knob
        unstable = str(error)
        report.problems.append(unstable)
    nonfinite, overflowed = task.unstable_totals
    report.lines.append(f"  buffer overflow: {overflowed} world resets (non-finite state/reward/obs: {nonfinite})")
    if overflowed and not unstable:
        report.problems.append(f"contact/constraint buffers overflowed {overflowed} times: raise task.sim.nconmax "
                               f"(now {sizes.nconmax}) / task.sim.njmax (now {sizes.njmax})")
    if nonfinite and not unstable:
        report.problems.append(f"{nonfinite} worlds went non-finite (NaN/inf) under random actions")
    if rows > njmax:
        report.problems.append(f"constraint rows exceeded njmax={njmax} (peak {rows}): rows past it are dropped; "
                               f"raise task.sim.njmax")
    elif rows > NEAR_FULL * njmax:
        report.warnings.append(f"constraint rows peaked at {rows} of njmax={njmax}; consider raising task.sim.njmax")
    if contacts > naconmax:
        report.problems.append(f"contacts exceeded the pool size {naconmax} (peak {contacts}); raise task.sim.nconmax")
    elif contacts > NEAR_FULL * naconmax:
        report.warnings.append(f"contacts peaked at {contacts} of {naconmax}; consider raising task.sim.nconmax")


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    seconds, overrides = DEFAULT_SECONDS, []
    for arg in args:
        key, _, value = arg.partition("=")
        if key == "check_seconds":
            try:
                seconds = float(value)
            except ValueError:
                print(f"error: check_seconds={value!r} is not a number of seconds", file=sys.stderr)
                return 2
        else:
            overrides.append(arg)
    report = run_check(overrides, seconds)
    print(report.text(), flush=True)
    return 0 if report.ok else 1


if __name__ == "__main__":
    sys.exit(main())
