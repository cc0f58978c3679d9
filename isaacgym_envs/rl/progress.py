"""Training progress: a live bar on a terminal, one plain line per few epochs otherwise (CI, SLURM logs).

rl_games keeps printing its own `fps step: ...` line every epoch (benchmarks parse it); this adds what it lacks:
epoch / max, measured env steps per second, mean episode reward and length, and the time left.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import IO


@dataclass(frozen=True)
class EpochStats:
    """What the progress display shows after one epoch."""

    epoch: int  # epochs finished, counting those of a resumed checkpoint
    max_epochs: int  # -1: bounded by frames (or unbounded)
    frames: int  # env steps so far (all envs), counting those of a resumed checkpoint
    max_frames: int  # -1: bounded by epochs (or unbounded)
    steps_per_s: float  # env steps per second over the last epoch, wall clock (rollout + learning)
    reward: float  # mean return of recently finished episodes; nan before the first one ends
    length: float  # mean length of recently finished episodes; nan before the first one ends
    eta_s: float  # seconds left; nan when the run is unbounded


def format_duration(seconds: float) -> str:
    """`H:MM:SS`, or `?` when unknown."""
    if not math.isfinite(seconds):
        return "?"
    seconds = int(round(max(seconds, 0.0)))
    return f"{seconds // 3600}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


def format_line(stats: EpochStats) -> str:
    """`epoch 3/100 | 12,345 steps/s | reward 45.1 | length 60 | ETA 0:01:02`."""
    epoch = f"epoch {stats.epoch}/{stats.max_epochs}" if stats.max_epochs > 0 else f"epoch {stats.epoch}"
    if stats.max_epochs <= 0 and stats.max_frames > 0:
        epoch += f" (frames {stats.frames:,}/{stats.max_frames:,})"
    reward = f"{stats.reward:.1f}" if math.isfinite(stats.reward) else "n/a"
    length = f"{stats.length:.0f}" if math.isfinite(stats.length) else "n/a"
    return (f"{epoch} | {stats.steps_per_s:,.0f} steps/s | reward {reward} | length {length} | "
            f"ETA {format_duration(stats.eta_s)}")


class TrainingProgress:
    """Feeds `EpochStats` to a rich live bar (terminal) or prints `format_line` every `every` epochs (no terminal).

    `update` takes rl_games' counters once per epoch; rates and the ETA use the time this process spent training
    (rl_games' `total_time`), so a resumed run's ETA counts only the epochs it ran itself.
    """

    def __init__(self, max_epochs: int, max_frames: int = -1, *, stream: IO[str] | None = None,
                 live: bool | None = None, every: int | None = None) -> None:
        self.max_epochs = max_epochs
        self.max_frames = max_frames
        self.stream = stream if stream is not None else sys.stdout
        self.live = self._is_terminal(self.stream) if live is None else live
        self.every = every if every is not None else max(1, max_epochs // 100 if max_epochs > 0 else 10)
        self._first: tuple[int, int] | None = None  # (epoch, frames) before this process's first epoch
        self._last = (0.0, 0)  # (training seconds, frames) at the previous update
        self._bar = None
        self._bar_task = None
        self.last_line = ""

    @staticmethod
    def _is_terminal(stream: IO[str]) -> bool:
        try:
            return stream.isatty()
        except (AttributeError, ValueError):
            return False

    def start(self) -> None:
        """Show the live bar now (on a terminal); without it the first `update` starts the display."""
        if self.live and self._bar is None:
            self._start_bar()

    def _start_bar(self) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        console = Console(file=self.stream, force_terminal=True)
        # redirect_stdout: rl_games' own prints appear above the bar instead of tearing it.
        self._bar = Progress(TextColumn("epoch"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[info]}"),
                             TimeRemainingColumn(), console=console, redirect_stdout=self.stream is sys.stdout,
                             redirect_stderr=False, transient=False)
        total = self.max_epochs if self.max_epochs > 0 else None
        self._bar_task = self._bar.add_task("train", total=total, completed=0, info="")
        self._bar.start()

    def update(self, epoch: int, frames: int, epoch_frames: int, elapsed_s: float, reward: float,
               length: float) -> EpochStats:
        """Record one finished epoch: `frames` env steps so far (`epoch_frames` of them in this epoch),
        `elapsed_s` seconds of training in this process so far."""
        if self._first is None:
            self._first = (epoch - 1, frames - epoch_frames)
            self._last = (0.0, frames - epoch_frames)
        last_time, last_frames = self._last
        steps_per_s = (frames - last_frames) / max(elapsed_s - last_time, 1e-9)
        self._last = (elapsed_s, frames)
        first_epoch, first_frames = self._first
        if self.max_epochs > 0:
            done, left = epoch - first_epoch, self.max_epochs - epoch
        elif self.max_frames > 0:
            done, left = frames - first_frames, self.max_frames - frames
        else:
            done, left = 0, math.nan
        eta = elapsed_s / done * max(left, 0) if done > 0 else math.nan
        stats = EpochStats(epoch, self.max_epochs, frames, self.max_frames, steps_per_s, reward, length, eta)
        self.last_line = format_line(stats)
        if self.live:
            self.start()
            info = self.last_line.split(" | ", 1)[1].rsplit(" | ETA", 1)[0]
            self._bar.update(self._bar_task, completed=epoch, info=info)
        elif epoch % self.every == 0 or epoch == first_epoch + 1 or epoch == self.max_epochs:
            print(self.last_line, file=self.stream, flush=True)
        return stats

    def close(self) -> None:
        """Stop the live bar (leaves its last state on screen); safe to call twice."""
        if self._bar is not None:
            self._bar.stop()
            self._bar = None
