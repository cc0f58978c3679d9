"""End-of-run summary: mean episode reward and length against env steps, as `<run_dir>/summary.png`."""

from __future__ import annotations

import logging
import math
import os

RUNNING_LABEL = "running, no episode finished yet"


def plot_summary(history: list[dict], path: str, title: str = "") -> str | None:
    """Write the PNG from the observer's per-epoch rows (`frame`, `episode/reward_mean`, `episode/length_mean`).

    Epochs before the first finished episode are drawn dashed from `episode/running_reward_mean` /
    `running_length_mean` (the unfinished episodes' returns so far) and labelled so; a run with no epoch at all
    gets a plot saying that. Returns the path, or None when plotting failed (a warning is printed; the run is not
    failed for it). Written atomically.
    """
    try:
        _write_plot(history, path, title)
    except Exception as error:  # a plot must never fail a finished run
        print(f"warning: summary plot not written ({type(error).__name__}: {error})")
        return None
    print(f"summary plot: {path}")
    return path


def _series(history: list[dict], key: str) -> tuple[list[float], list[float]]:
    rows = [row for row in history if math.isfinite(row.get(key, math.nan))]
    return [row["frame"] for row in rows], [row[key] for row in rows]


def _write_plot(history: list[dict], path: str, title: str) -> None:
    logging.getLogger("matplotlib").setLevel(logging.WARNING)  # no 'generated new fontManager' in the run's log
    import matplotlib

    matplotlib.use("Agg")  # no display needed; set before pyplot is imported
    import matplotlib.pyplot as plt

    fig, (reward_ax, length_ax) = plt.subplots(2, 1, sharex=True, figsize=(7, 6), constrained_layout=True)
    for ax, name, color in ((reward_ax, "reward", "tab:blue"), (length_ax, "length", "tab:orange")):
        running = _series(history, f"episode/running_{name}_mean")
        finished = _series(history, f"episode/{name}_mean")
        if running[0]:
            ax.plot(*running, color=color, linestyle="--", alpha=0.7, label=RUNNING_LABEL)
        if finished[0]:
            ax.plot(*finished, color=color, label="finished episodes")
        if running[0]:
            ax.legend(loc="best", fontsize="small")
        ax.grid(alpha=0.3)
    reward_ax.set_ylabel("mean episode reward")
    length_ax.set_ylabel("mean episode length (steps)")
    length_ax.set_xlabel("env steps")
    if not history:
        reward_ax.text(0.5, 0.5, "no epoch finished", ha="center", va="center", transform=reward_ax.transAxes)
    if title:
        reward_ax.set_title(title)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    tmp = os.path.join(folder, f".tmp-{os.getpid()}-{os.path.basename(path)}")
    try:
        fig.savefig(tmp, dpi=100, format="png")
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
