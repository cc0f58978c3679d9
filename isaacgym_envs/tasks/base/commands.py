"""Per-world velocity commands for legged tasks: (forward, lateral, yaw rate) in the base frame, drawn per world.

Each world draws its command uniformly from per-component ranges on its reset (IsaacGymEnvs' Anymal), and again
every `resampling_time` seconds where that is set (legged_gym). A `standing_fraction` of the draws are the zero
command, so policies also learn to stand still, and a `forward_fraction` walk straight ahead (mjlab's
`rel_forward_envs`: vx = max(|vx|, 0.3 m/s), no vy, no yaw rate), an easy command that every gait starts from;
`zero_below` zeroes commands whose xy speed is below it (IsaacGymEnvs
AnymalTerrain: 0.25 m/s). `fixed` gives every world one command for the whole run, for playback
(`task.env.commands.fixed=[1.0,0.0,0.0]`). All of it is masked tensor work on the task's device and generator: no
host sync in the step. `log_scalars` gives the per-epoch means that reach the metrics as `commands/*`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional

import torch

from isaacgym_envs.utils.errors import ConfigError

COMPONENTS = ("lin_vel_x", "lin_vel_y", "yaw_rate")  # command columns: m/s, m/s, rad/s (base frame)
HEADING_GAIN = 0.5  # yaw-rate command = clip(HEADING_GAIN x heading error, -1, 1) rad/s (IsaacGymEnvs)
FORWARD_MIN_SPEED = 0.3  # m/s, the slowest forward-only command (mjlab's UniformVelocityCommand)


@dataclass
class CommandsConfig:
    """How a legged task's velocity commands are drawn (`task.env.commands`); the ranges are the task's."""

    resampling_time: float = 0.0  # s between new commands within an episode; 0: only on reset (IsaacGymEnvs Anymal)
    standing_fraction: float = 0.0  # fraction of draws that are the zero command (stand still)
    # fraction of draws that are forward-only: vx = max(|drawn vx|, 0.3) m/s, vy = 0, yaw rate 0 (mjlab's
    # rel_forward_envs); standing draws win where both fall
    forward_fraction: float = 0.0
    zero_below: float = 0.0  # m/s: a drawn command whose xy speed is below this becomes zero (0: never)
    # [vx m/s, vy m/s, yaw rate rad/s]: every world always gets this command (playback); null: draw them
    fixed: Optional[List[float]] = None

    def __post_init__(self) -> None:
        key = "task.env.commands"
        if self.resampling_time < 0 or self.zero_below < 0:
            raise ConfigError(f"{key}: resampling_time={self.resampling_time} and zero_below={self.zero_below} must "
                              f"be >= 0")
        for name in ("standing_fraction", "forward_fraction"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ConfigError(f"{key}.{name}={getattr(self, name)} is not allowed: it must be in [0, 1]")
        if self.fixed is not None and len(self.fixed) != len(COMPONENTS):
            raise ConfigError(f"{key}.fixed={list(self.fixed)} is not allowed: it must be [vx, vy, yaw_rate] "
                              f"(m/s, m/s, rad/s) or null")


@dataclass
class HeadingCommandsConfig(CommandsConfig):
    """CommandsConfig with heading commands (IsaacGymEnvs AnymalTerrain, legged_gym)."""

    # true: the third drawn column is a heading (rad, world frame) and the yaw-rate command follows it,
    # clip(0.5 x (heading - yaw), -1, 1); a `fixed` command is a yaw rate
    heading_command: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.heading_command and self.forward_fraction > 0:
            raise ConfigError(f"task.env.commands.forward_fraction={self.forward_fraction} is not allowed with "
                              f"heading_command true (a drawn heading turns the base): set heading_command false or "
                              f"forward_fraction 0")


def check_ranges(ranges: dict[str, List[float]], where: str) -> None:
    """One line for a range that is not [low, high] with low <= high."""
    for name, bounds in ranges.items():
        if len(bounds) != 2 or bounds[0] > bounds[1]:
            raise ConfigError(f"{where}.{name}={list(bounds)} is not allowed: it must be [low, high] with low <= high")


class VelocityCommands:
    """The commands of N worlds: `command` (N, 3) [vx m/s, vy m/s, yaw rate rad/s], base frame, updated in place.

    ranges: (3, 2) [low, high] per component, in COMPONENTS order; control_dt: s per control step (for
    `resampling_time`). Draws come from `generator`, so a seeded run repeats its commands.
    """

    def __init__(self, cfg: CommandsConfig, ranges: list[list[float]], num_envs: int, generator: torch.Generator,
                 control_dt: float) -> None:
        dev = generator.device
        self.cfg = cfg
        self.generator = generator
        bounds = torch.tensor(ranges, dtype=torch.float32, device=dev)
        self.low, self.width = bounds[:, 0], bounds[:, 1] - bounds[:, 0]
        self.command = torch.zeros(num_envs, len(COMPONENTS), device=dev)
        self.fixed = None if cfg.fixed is None else torch.tensor(cfg.fixed, dtype=torch.float32, device=dev)
        self.resampling_steps = round(cfg.resampling_time / control_dt) if cfg.resampling_time > 0 else 0
        # Per-epoch sums on the device: mean |command| per component, the standing fraction, and the steps.
        self._sums = torch.zeros(len(COMPONENTS) + 1, device=dev)
        self._steps = torch.zeros((), device=dev)

    def resample(self, env_mask: torch.Tensor) -> None:
        """New commands in the worlds where `env_mask` (N,) is True (the fixed command, if one is set)."""
        n = self.command.shape[0]
        if self.fixed is not None:
            self.command.copy_(torch.where(env_mask.unsqueeze(-1), self.fixed, self.command))
            return
        draw = torch.rand(n, len(COMPONENTS), device=self.low.device, generator=self.generator) * self.width + self.low
        if self.cfg.forward_fraction > 0:
            forward = torch.rand(n, device=self.low.device, generator=self.generator) < self.cfg.forward_fraction
            straight = torch.stack([draw[:, 0].abs().clamp(min=FORWARD_MIN_SPEED), torch.zeros_like(draw[:, 0]),
                                    torch.zeros_like(draw[:, 0])], -1)
            draw = torch.where(forward.unsqueeze(-1), straight, draw)
        stand = torch.rand(n, device=self.low.device, generator=self.generator) < self.cfg.standing_fraction
        if self.cfg.zero_below > 0:
            stand |= torch.linalg.vector_norm(draw[:, :2], dim=-1) < self.cfg.zero_below
        draw.masked_fill_(stand.unsqueeze(-1), 0.0)
        self.command.copy_(torch.where(env_mask.unsqueeze(-1), draw, self.command))

    def step(self, progress: torch.Tensor) -> None:
        """Once per control step, with each world's control steps since its reset `progress` (N,): resample the
        worlds whose `resampling_time` is up, and add this step's command statistics to the epoch's."""
        if self.resampling_steps:
            self.resample((progress % self.resampling_steps == 0) & (progress > 0))
        standing = (self.command == 0.0).all(-1).float().mean()
        self._sums += torch.cat([self.command.abs().mean(0), standing.unsqueeze(0)])
        self._steps += 1

    def log_scalars(self) -> dict[str, float]:
        """`commands/<component>_abs` (mean |command| per world-step) and `commands/standing_fraction` since the last
        call (one host read per epoch)."""
        values = (self._sums / self._steps.clamp(min=1)).tolist()
        self._sums.zero_()
        self._steps.zero_()
        names = [f"{name}_abs" for name in COMPONENTS] + ["standing_fraction"]
        return {f"commands/{name}": value for name, value in zip(names, values)}


def wrap_to_pi(angles: torch.Tensor) -> torch.Tensor:
    """Angles (rad) into (-pi, pi] (IsaacGymEnvs' wrap_to_pi)."""
    angles = torch.remainder(angles, 2 * math.pi)
    return angles - 2 * math.pi * (angles > math.pi)


class HeadingCommands(VelocityCommands):
    """VelocityCommands whose yaw-rate column follows a heading target when `heading_command` is on (and no `fixed`
    command is set): `heading` (N,) rad, world frame, is the drawn third column, and `follow_heading` sets the yaw-rate
    command to clip(0.5 x wrap(heading - yaw), -1, 1) rad/s from each base's yaw (`root_quat_w` (N, 4) view)."""

    def __init__(self, cfg: HeadingCommandsConfig, ranges: list[list[float]], num_envs: int,
                 generator: torch.Generator, control_dt: float, root_quat_w: torch.Tensor) -> None:
        super().__init__(cfg, ranges, num_envs, generator, control_dt)
        self.follows_heading = cfg.heading_command and cfg.fixed is None
        self.root_quat_w = root_quat_w
        self.heading = torch.zeros(num_envs, device=root_quat_w.device)

    def resample(self, env_mask: torch.Tensor) -> None:
        super().resample(env_mask)
        if self.follows_heading:
            torch.where(env_mask, self.command[:, 2], self.heading, out=self.heading)
            self.follow_heading()

    def follow_heading(self) -> None:
        """The yaw-rate command of every world from its heading error now (no-op without heading commands)."""
        if self.follows_heading:
            w, x, y, z = self.root_quat_w.unbind(-1)
            yaw = torch.atan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z))  # of the base's forward axis
            self.command[:, 2] = torch.clamp(HEADING_GAIN * wrap_to_pi(self.heading - yaw), -1.0, 1.0)
