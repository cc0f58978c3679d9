"""Print the README's throughput tables (markdown) from the committed results: python benchmarks/make_table.py

Throughput rows come from `throughput.py` JSON. Where a row ran no training, the median `fps total` of a
committed training-run summary on the same card fills the PPO column, marked as such
(`results/runs/<task>_<num_envs>_<card>_<label>.json`, written by `summarize_run.py`).
A second table lists `step_variants.py` results.
"""

from __future__ import annotations

import json
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"


def card_slug(card: str) -> str:
    """As `throughput.card_slug` (not imported: that module loads the simulator)."""
    return card.replace(" ", "_").replace("/", "_").replace("(", "").replace(")", "").replace(",", "")


def run_summary_fps(task: str, num_envs: int, card: str) -> str | None:
    """`results/runs/<task>_<num_envs>_<card>_<label>.json`: a training run on the same card."""
    prefix = f"{task}_{num_envs}_{card_slug(card)}_"
    for path in sorted((RESULTS / "runs").glob(prefix + "*.json")):
        fps = json.loads(path.read_text()).get("fps_total_median")
        if fps:
            return f"{fps:,.0f} (median, {path.stem[len(prefix):].replace('_', ' ')} training run)"
    return None


def throughput_table() -> None:
    print("| task | card | num_envs | raw MuJoCo Warp | VecTask.step | % of raw | PPO training (fps total) "
          "| MuJoCo C (all host threads) | GPU KiB/world | commit |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---|")
    for path in sorted(RESULTS.glob("*.json")):
        result = json.loads(path.read_text())
        if "mujoco_c" not in result:
            continue
        cpu = result["mujoco_c"]
        for row in result["rows"]:
            train = row.get("train", {}).get("fps_total")
            train_text = f"{train:,.0f}" if train else run_summary_fps(result["task"], row["num_envs"], result["card"])
            train_text = train_text or "not run"
            print(f"| {result['task']} | {result['card']} | {row['num_envs']:,} | {row['raw_env_steps_per_s']:,.0f} "
                  f"| {row['vectask_steps_per_s']:,.0f} | {100 * row['vectask_fraction_of_raw']:.0f}% | {train_text} "
                  f"| {cpu['env_steps_per_s']:,.0f} ({cpu['threads']} threads) "
                  f"| {row['gpu_bytes_per_world'] / 1024:.1f} | {result['commit']} |")


def variants_table() -> None:
    print("| task | card | num_envs | variant | VecTask.step env steps/s | vs default | commit |")
    print("|---|---|---:|---|---:|---:|---|")
    for path in sorted(RESULTS.glob("*_variants.json")):
        result = json.loads(path.read_text())
        if "train_variants" in path.name:
            continue
        rows = [r for r in result["rows"] if "env_steps_per_s" in r]
        base = next((r["env_steps_per_s"] for r in rows if r["variant"] == "default"), None)
        for r in rows:
            ratio = f"{r['env_steps_per_s'] / base:.1%}" if base else "-"
            print(f"| {result['task']} | {result['card']} | {result['num_envs']:,} | {r['variant']} "
                  f"| {r['env_steps_per_s']:,.0f} | {ratio} | {result['commit']} |")


if __name__ == "__main__":
    throughput_table()
    print()
    variants_table()
