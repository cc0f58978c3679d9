"""Print the README's throughput table (markdown) from the committed results: python benchmarks/make_table.py"""

from __future__ import annotations

import json
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"


def main() -> None:
    print("| task | card | num_envs | raw MuJoCo Warp | VecTask.step | % of raw | PPO training (fps total) "
          "| MuJoCo C (all host threads) | GPU KiB/world | commit |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---|")
    for path in sorted(RESULTS.glob("*.json")):
        result = json.loads(path.read_text())
        cpu = result["mujoco_c"]
        for row in result["rows"]:
            train = row.get("train", {}).get("fps_total")
            train_text = f"{train:,.0f}" if train else "not run"
            print(f"| {result['task']} | {result['card']} | {row['num_envs']:,} | {row['raw_env_steps_per_s']:,.0f} "
                  f"| {row['vectask_steps_per_s']:,.0f} | {100 * row['vectask_fraction_of_raw']:.0f}% | {train_text} "
                  f"| {cpu['env_steps_per_s']:,.0f} ({cpu['threads']} threads) "
                  f"| {row['gpu_bytes_per_world'] / 1024:.1f} | {result['commit']} |")


if __name__ == "__main__":
    main()
