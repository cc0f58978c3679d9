"""Training progress: a live bar on a terminal, one plain line per few epochs otherwise (CI, SLURM logs).

rl_games' own `fps step: ...` line is printed only with `verbose=True` (benchmarks pass it); this shows epoch / max,
measured env steps per second, mean episode reward and length (or, before any episode has finished, the running
returns, labelled as such) and the time left. The time left leaves out this process's first epoch, which includes
Warp's kernel compilation (tens of seconds per model on a cold cache). On the CPU a run that would take long gets
one note with its estimated time and a `max_iterations` that would finish in minutes.
"""

from __future__ import annotations

import math
import statistics
import sys
from dataclasses import dataclass
from typing import IO

WARMUP_ETA = "? (first epoch compiles kernels)"  # shown instead of an ETA until a timed epoch has run
RECENT_EPOCHS = 10  # the ETA uses the median duration of this many latest epochs (after the first)


@dataclass(frozen=True)
class EpochStats:
    """What the progress display shows after one epoch."""

    epoch: int  # epochs finished, counting those of a resumed checkpoint
    max_epochs: int  # -1: bounded by frames (or unbounded)
    frames: int  # env steps so far (all envs), counting those of a resumed checkpoint
    max_frames: int  # -1: bounded by epochs (or unbounded)
    steps_per_s: float  # env steps per second over the last epoch, wall clock (rollout + learning)
    reward: float  # mean return of recently finished episodes; with `running`, the mean running return instead
    length: float  # mean length of recently finished episodes; with `running`, the mean running length
    eta_s: float  # seconds left; nan when the run is unbounded or no timed epoch has run yet
    running: bool = False  # no episode has finished yet: reward/length are of the unfinished episodes
    warming_up: bool = False  # only this process's first epoch (kernel compilation) has run: no ETA yet


def format_duration(seconds: float) -> str:
    """`H:MM:SS`, or `?` when unknown."""
    if not math.isfinite(seconds):
        return "?"
    seconds = int(round(max(seconds, 0.0)))
    return f"{seconds // 3600}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


def format_episodes(reward: float, length: float, running: bool) -> str:
    """`reward 45.1 | length 60`, or `no episode finished yet: running reward 12.3, length 48`."""
    reward_text = f"{reward:.1f}" if math.isfinite(reward) else "n/a"
    length_text = f"{length:.0f}" if math.isfinite(length) else "n/a"
    if running:
        return f"no episode finished yet: running reward {reward_text}, length {length_text}"
    return f"reward {reward_text} | length {length_text}"


def format_line(stats: EpochStats) -> str:
    """`epoch 3/100 | 12,345 steps/s | reward 45.1 | length 60 | ETA 0:01:02`."""
    epoch = f"epoch {stats.epoch}/{stats.max_epochs}" if stats.max_epochs > 0 else f"epoch {stats.epoch}"
    if stats.max_epochs <= 0 and stats.max_frames > 0:
        epoch += f" (frames {stats.frames:,}/{stats.max_frames:,})"
    eta = WARMUP_ETA if stats.warming_up else format_duration(stats.eta_s)
    return (f"{epoch} | {stats.steps_per_s:,.0f} steps/s | {format_episodes(stats.reward, stats.length, stats.running)}"
            f" | ETA {eta}")


@dataclass(frozen=True)
class CpuRun:
    """What a CPU run's long-run note needs: its size, and when a run counts as long."""

    num_envs: int
    horizon: int  # env steps per env per epoch
    long_s: float = 600.0  # note runs whose estimated time exceeds this
    target_s: float = 300.0  # suggest a max_iterations that takes about this long


def long_cpu_run_note(cpu: CpuRun, max_epochs: int, epochs_left: int, eta_s: float, steps_per_s: float) -> str | None:
    """One line when the run's estimated time passes `cpu.long_s`: the estimate, and the max_iterations that takes
    about `cpu.target_s` at the measured rate. It keeps num_envs: fewer envs do not make PPO on the CPU faster per
    env step (Ant, 2-core machine: 980 env steps/s at 256 envs, 4,500-5,200 at 4096), so only this rate is known."""
    if not math.isfinite(eta_s) or eta_s <= cpu.long_s or steps_per_s <= 0:
        return None
    epochs = int(cpu.target_s * steps_per_s / (cpu.num_envs * cpu.horizon))
    if epochs >= 100:
        epochs = epochs // 10 * 10
    epochs = max(1, min(epochs, max_epochs if max_epochs > 0 else epochs))
    return (f"note: on the CPU this run needs about {format_duration(eta_s)} more ({epochs_left} epochs of "
            f"{cpu.num_envs} envs x {cpu.horizon} steps at {steps_per_s:,.0f} env steps/s); max_iterations={epochs} "
            f"takes about {format_duration(epochs * cpu.num_envs * cpu.horizon / steps_per_s)} "
            f"(Ctrl-C stops a run and saves it)")


class TrainingProgress:
    """Feeds `EpochStats` to a rich live bar (terminal) or prints `format_line` every `every` epochs (no terminal).

    `update` takes rl_games' counters once per epoch; rates and the ETA use the time this process spent training
    (rl_games' `total_time`), so a resumed run's ETA counts only the epochs it ran itself, and leave out the
    process's first epoch (kernel compilation).
    """

    def __init__(self, max_epochs: int, max_frames: int = -1, *, stream: IO[str] | None = None,
                 live: bool | None = None, every: int | None = None, cpu: CpuRun | None = None) -> None:
        self.max_epochs = max_epochs
        self.max_frames = max_frames
        self.cpu = cpu  # a CPU run: one note if it would take long
        self.noted_long_run = False
        self._durations: list[float] = []  # wall seconds of each epoch of this process
        self._epoch_frames: list[int] = []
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
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

        console = Console(file=self.stream, force_terminal=True)
        # redirect_stdout: rl_games' own prints appear above the bar instead of tearing it.
        # Our ETA, not rich's own: rich's would count the compiling first epoch.
        self._bar = Progress(TextColumn("epoch"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[info]}"),
                             TextColumn("ETA {task.fields[eta]}"), console=console,
                             redirect_stdout=self.stream is sys.stdout, redirect_stderr=False, transient=False)
        total = self.max_epochs if self.max_epochs > 0 else None
        self._bar_task = self._bar.add_task("train", total=total, completed=0,
                                            info="first epoch: compiling kernels", eta="?")
        self._bar.start()

    def say(self, text: str) -> None:
        """Print one line above the live bar (or to the stream without one)."""
        if self._bar is not None:
            self._bar.console.print(text, markup=False, highlight=False)
        else:
            print(text, file=self.stream, flush=True)

    def update(self, epoch: int, frames: int, epoch_frames: int, elapsed_s: float, reward: float,
               length: float, running: bool = False) -> EpochStats:
        """Record one finished epoch: `frames` env steps so far (`epoch_frames` of them in this epoch),
        `elapsed_s` seconds of training in this process so far; `running`: no episode has finished yet, so
        `reward`/`length` are the running returns and lengths of the unfinished episodes."""
        if self._first is None:
            self._first = (epoch - 1, frames - epoch_frames)
            self._last = (0.0, frames - epoch_frames)
        last_time, last_frames = self._last
        seconds = max(elapsed_s - last_time, 1e-9)
        steps_per_s = (frames - last_frames) / seconds
        self._durations.append(seconds)
        self._epoch_frames.append(frames - last_frames)
        self._last = (elapsed_s, frames)
        first_epoch, _ = self._first
        eta, recent_rate = self._eta(epoch, frames)
        finished = (self.max_epochs > 0 and epoch >= self.max_epochs) or (0 < self.max_frames <= frames)
        warming_up = len(self._durations) < 2 and not finished
        stats = EpochStats(epoch, self.max_epochs, frames, self.max_frames, steps_per_s, reward, length,
                           0.0 if finished else eta, running, warming_up)
        self.last_line = format_line(stats)
        if self.live:
            self.start()
            info = self.last_line.split(" | ", 1)[1].rsplit(" | ETA", 1)[0]
            eta_text = WARMUP_ETA if warming_up else format_duration(stats.eta_s)
            self._bar.update(self._bar_task, completed=epoch, info=info, eta=eta_text)
        elif epoch % self.every == 0 or epoch == first_epoch + 1 or finished:
            print(self.last_line, file=self.stream, flush=True)
        if self.cpu is not None and not self.noted_long_run and not warming_up:
            note = long_cpu_run_note(self.cpu, self.max_epochs, max(self.max_epochs - epoch, 0), eta, recent_rate)
            self.noted_long_run = True  # judged once, on the first timed epoch
            if note:
                self.say(note)
        return stats

    def _eta(self, epoch: int, frames: int) -> tuple[float, float]:
        """(seconds left, env steps/s) from the latest epochs of this process, leaving out its first (compilation)
        unless it is the only one; nan while only the first has run or the run is unbounded."""
        if len(self._durations) < 2:
            return math.nan, math.nan
        durations, epoch_frames = self._durations[1:][-RECENT_EPOCHS:], self._epoch_frames[1:][-RECENT_EPOCHS:]
        rate = sum(epoch_frames) / sum(durations)
        if self.max_epochs > 0:
            return statistics.median(durations) * max(self.max_epochs - epoch, 0), rate
        if self.max_frames > 0:
            return max(self.max_frames - frames, 0) / rate, rate
        return math.nan, rate

    def close(self) -> None:
        """Stop the live bar (leaves its last state on screen); safe to call twice."""
        if self._bar is not None:
            self._bar.stop()
            self._bar = None
