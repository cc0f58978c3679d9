"""End-of-run summary: mean episode reward and length against env steps, as `<run_dir>/summary.png`."""

from __future__ import annotations

import math
import os


def plot_summary(history: list[dict], path: str, title: str = "") -> str | None:
    """Write the PNG from the observer's per-epoch rows (`frame`, `episode/reward_mean`, `episode/length_mean`).

    Returns the path, or None when no epoch finished an episode (nothing to plot) or plotting failed (a warning is
    printed; the run is not failed for it). Written atomically.
    """
    rows = [row for row in history if math.isfinite(row.get("episode/reward_mean", math.nan))]
    if not rows:
        return None
    try:
        _write_plot(rows, path, title)
    except Exception as error:  # a plot must never fail a finished run
        print(f"warning: summary plot not written ({type(error).__name__}: {error})")
        return None
    print(f"summary plot: {path}")
    return path


def _write_plot(rows: list[dict], path: str, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")  # no display needed; set before pyplot is imported
    import matplotlib.pyplot as plt

    steps = [row["frame"] for row in rows]
    fig, (reward_ax, length_ax) = plt.subplots(2, 1, sharex=True, figsize=(7, 6), constrained_layout=True)
    reward_ax.plot(steps, [row["episode/reward_mean"] for row in rows], color="tab:blue")
    reward_ax.set_ylabel("mean episode reward")
    length_ax.plot(steps, [row.get("episode/length_mean", math.nan) for row in rows], color="tab:orange")
    length_ax.set_ylabel("mean episode length (steps)")
    length_ax.set_xlabel("env steps")
    for ax in (reward_ax, length_ax):
        ax.grid(alpha=0.3)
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
