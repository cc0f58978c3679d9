"""Write benchmarks/RESULTS.md from the committed JSON files: python -m benchmarks table [check=1]

    python -m benchmarks table [results=benchmarks/results] [out=benchmarks/RESULTS.md] [check=0]

Every figure on the page comes from a JSON file under `results` (and results/runs/), each table with the card,
date, versions and commit its files recorded ("not recorded" where a file has none). Where a throughput row ran no
training, the median `fps total` of a committed training-run summary on the same card fills the PPO column, marked
as such (`results/runs/<task>_<num_envs>_<card>_<label>.json`). check=1 writes nothing and fails when `out` differs
from what the JSON gives (tests/test_benchmark.py does the same).
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

from benchmarks.common import RESULTS, ROOT, card_slug, parse_args

DEFAULTS = {"results": str(RESULTS), "out": str(ROOT / "benchmarks" / "RESULTS.md"), "check": "0"}
NOT_RECORDED = "not recorded"


# A throughput row's `physics` (older rows are warp); a memory row's (mujoco_rollout: the rollout engine)
PHYSICS = {"warp": "MuJoCo Warp", "mujoco": "MuJoCo C", "mujoco_rollout": "MuJoCo C (rollout engine)"}

class Page:
    """The results files, read once, and the markdown built from them."""

    def __init__(self, results: Path, out: Path) -> None:
        self.results, self.base = results, out.parent
        self.files = {path: json.loads(path.read_text()) for path in sorted(results.glob("*.json"))
                      if not path.name.endswith("_trace.json")}
        self.runs = {path: json.loads(path.read_text()) for path in sorted((results / "runs").glob("*.json"))}
        self.sources: list[Path] = []

    def link(self, path: Path) -> str:
        return f"[{path.name}]({Path(os.path.relpath(path, self.base)).as_posix()})"

    def of_kind(self, kind: str) -> dict[Path, dict]:
        return {path: data for path, data in self.files.items() if kind_of(path, data) == kind}

    def source_list(self, files: dict[Path, dict]) -> list[str]:
        """One line per file: card, date, commit, versions, and the command where recorded."""
        lines = ["", "Sources:", ""]
        for path, data in files.items():
            line = (f"- {self.link(path)}: {data.get('card', 'card ' + NOT_RECORDED)}, {date_of(data)}, "
                    f"commit {data.get('commit', NOT_RECORDED)}, {versions_of(data)}")
            if data.get("command"):
                line += f"; command as run then: `{data['command']}`"
            lines.append(line)
        return lines

    def run_summary_fps(self, task: str, num_envs: int, card: str) -> str | None:
        """A training run's median fps total on the same card (results/runs/<task>_<num_envs>_<card>_<label>)."""
        prefix = f"{task}_{num_envs}_{card_slug(card)}_"
        for path, data in self.runs.items():
            if path.name.startswith(prefix) and data.get("fps_total_median"):
                label = path.stem[len(prefix):].replace("_", " ")
                return f"{data['fps_total_median']:,.0f} (median, {label} training run)"
        return None

    def throughput(self) -> list[str]:
        files = self.of_kind("throughput")
        lines = ["## Throughput against the raw simulator and MuJoCo C", "",
                 "`python -m benchmarks throughput`: env steps/s (physics steps/s / substeps) of each physics engine "
                 "bare (raw MuJoCo Warp: its graph-captured step; MuJoCo C: `mujoco.rollout` once per control step, "
                 "the state fed back), `VecTask.step` on that engine (step graphs; on CUDA also without them), "
                 "rl_games PPO training on it (its `fps total`) and MuJoCo C's one long rollout on all host threads. "
                 "GPU memory per world is the drop in free device memory while building the task, divided by "
                 "worlds.", ""]
        if not files:
            return [*lines, "No committed results."]
        lines += ["| task | card | num_envs | physics | raw engine | VecTask.step | % of raw | VecTask.step, no step "
                  "graph | PPO training (fps total) | MuJoCo C rollout (all host threads) | GPU KiB/world | date "
                  "| commit |",
                  "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---|---|"]
        for data in files.values():
            cpu = data["mujoco_c"]
            for row in data["rows"]:
                train = row.get("train", {}).get("fps_total")
                train_text = (f"{train:,.0f}" if train else self.run_summary_fps(data["task"], row["num_envs"],
                                                                                 data["card"])) or "not run"
                eager = row.get("vectask_no_step_graph_steps_per_s")
                lines.append(
                    f"| {data['task']} | {data['card']} | {row['num_envs']:,} | {PHYSICS[row.get('physics', 'warp')]} "
                    f"| {row['raw_env_steps_per_s']:,.0f} "
                    f"| {row['vectask_steps_per_s']:,.0f} | {100 * row['vectask_fraction_of_raw']:.0f}% "
                    f"| {'not run' if eager is None else f'{eager:,.0f}'} | {train_text} "
                    f"| {cpu['env_steps_per_s']:,.0f} ({cpu['threads']} threads) "
                    f"| {row['gpu_bytes_per_world'] / 1024:.1f} | {date_of(data)} | {data['commit']} |")
        lines += ["", "### Start-up", "", "Process start to the first env step (the run's first task size).", "",
                  "| task | card | process start to first env step | imports | building the task | first step "
                  "| date | commit |", "|---|---|---:|---:|---:|---:|---|---|"]
        for data in files.values():
            parts = data.get("start_breakdown_s", {})
            cells = [f"{parts[k]:.1f} s" if k in parts else NOT_RECORDED
                     for k in ("imports_s", "build_task_s", "first_step_s")]
            lines.append(f"| {data['task']} | {data['card']} | {data['time_to_first_env_step_s']:.1f} s | "
                         f"{' | '.join(cells)} | {date_of(data)} | {data['commit']} |")
        return lines + self.source_list(files)

    def step_variants(self) -> list[str]:
        files = self.of_kind("step_variants")
        lines = ["## Step variants", "", "`python -m benchmarks steps`: `VecTask.step` env steps/s per step option, "
                 "whether two rollouts of the same seed and actions came out bit-identical, and (where measured) the "
                 "largest difference from an eager rollout at steps 1, 5, 10 and the last.", ""]
        if not files:
            return [*lines, "No committed results."]
        lines += ["| task | card | num_envs | variant | env steps/s | vs default | repeatable | graph mode "
                  "| max \\|eager - variant\\| by step | date | commit |",
                  "|---|---|---:|---|---:|---:|---|---|---|---|---|"]
        for data in files.values():
            base = next((r["env_steps_per_s"] for r in data["rows"] if r["variant"] == "default"
                         and "env_steps_per_s" in r), None)
            for r in data["rows"]:
                head = f"| {data['task']} | {data['card']} | {data['num_envs']:,} | {r['variant']} "
                tail = f"| {date_of(data)} | {data['commit']} |"
                if "error" in r:
                    lines.append(head + f"| error: {cell(r['error'][:120])} | | | | | " + tail)
                    continue
                ratio = f"{r['env_steps_per_s'] / base:.1%}" if base else "-"
                check = ", ".join(f"{k}: {v:.1e}" for k, v in r["vs_eager"].items()) if "vs_eager" in r else \
                    "not measured"
                lines.append(head + f"| {r['env_steps_per_s']:,.0f} | {ratio} | {r['repeatable']} "
                             f"(max diff {r['repeat_max_abs_diff']:.3g} after {r['repeat_steps']} steps) "
                             f"| {r['step_graph_mode']} | {check} " + tail)
        return lines + self.source_list(files)

    def train_variants(self) -> list[str]:
        files = self.of_kind("train_variants")
        lines = ["## Training variants", "", "`python -m benchmarks train`: rl_games PPO env steps/s (`fps total`, "
                 "median of the epochs after the first) per training option, one `train.py` run each.", ""]
        if not files:
            return [*lines, "No committed results."]
        lines += ["| task | card | num_envs | variant | overrides | fps total | vs default | fps step | epochs "
                  "| date | commit |", "|---|---|---:|---|---|---:|---:|---:|---:|---|---|"]
        for data in files.values():
            base = next((r["fps_total"] for r in data["rows"] if r["variant"] == "default" and "fps_total" in r),
                        None)
            for r in data["rows"]:
                head = (f"| {data['task']} | {data['card']} | {data['num_envs']:,} | {r['variant']} "
                        f"| {cell(' '.join(r['overrides'])) or '-'} ")
                tail = f"| {date_of(data)} | {data['commit']} |"
                if "error" in r:
                    lines.append(head + f"| error: {cell(r['error'][-120:])} | | | " + tail)
                    continue
                ratio = f"{r['fps_total'] / base:.1%}" if base else "-"
                lines.append(head + f"| {r['fps_total']:,.0f} | {ratio} | {r['fps_step']:,.0f} | {r['epochs']} "
                             + tail)
        return lines + self.source_list(files)

    def libraries(self) -> list[str]:
        files = self.of_kind("libraries")
        if not files:
            return []
        lines = ["## RL libraries", "", "`python -m benchmarks libraries`: mean episode reward after a training "
                 "time budget, and env steps/s (learning included).", "",
                 "| task | card | library | num_envs | budget s | reward | env steps/s | epochs | start-up s "
                 "| date | commit |", "|---|---|---|---:|---:|---:|---:|---:|---:|---|---|"]
        for data in files.values():
            for r in data["rows"]:
                head = f"| {data['task']} | {data['card']} | {r['library']} | {r['num_envs']:,} "
                if "error" in r:
                    lines.append(head + f"| | error: {cell(r['error'])} | | | | | {date_of(data)} "
                                 f"| {data['commit']} |")
                    continue
                reward = "n/a" if r["reward_at_budget"] is None else f"{r['reward_at_budget']:.1f}"
                lines.append(head + f"| {r['budget_s']:.0f} | {reward} | {fmt(r['env_steps_per_s'])} | {r['epochs']} "
                             f"| {fmt(r['startup_s'], '.1f')} | {date_of(data)} | {data['commit']} |")
        return lines + self.source_list(files)

    def cameras(self) -> list[str]:
        files = self.of_kind("cameras")
        if not files:
            return []
        lines = ["## Cameras", "", "`python -m benchmarks cameras`: one physics step and one batched camera render "
                 "per world count (frames/s = worlds / seconds).", "",
                 "| task | card | num_envs | physics ms | rgb ms | rgb frames/s | depth ms | depth frames/s | date "
                 "| commit |", "|---|---|---:|---:|---:|---:|---:|---:|---|---|"]
        for data in files.values():
            for r in data.get("render", []):
                lines.append(f"| {r['task']} | {data['card']} | {r['num_envs']:,} | {r['physics_step_ms']:.3f} "
                             f"| {r['rgb_render_ms']:.3f} | {r['rgb_frames_per_s']:,.0f} | {r['depth_render_ms']:.3f} "
                             f"| {r['depth_frames_per_s']:,.0f} | {date_of(data)} | {data['commit']} |")
        return lines + self.source_list(files)

    def memory(self) -> list[str]:
        files = self.of_kind("memory")
        if not files:
            return []
        lines = ["## Memory per world", "", "`python -m benchmarks memory`: a CPU training run's peak RSS per world "
                 "(the slope between two sizes, one epoch each), which train.py's memory check reads.", "",
                 "| task | physics | card | KiB per world | peak RSS (MiB) at num_envs | date | commit |",
                 "|---|---|---|---:|---|---|---|"]
        for data in files.values():
            for r in data.get("rows", []):
                peaks = ", ".join(f"{b / 2**20:,.0f} at {n:,}" for n, b in zip(r["sizes"], r["peak_rss_bytes"]))
                lines.append(f"| {r['task']} | {PHYSICS.get(r['physics'], r['physics'])} | {data['card']} "
                             f"| {r['cpu_bytes_per_world'] / 1024:.1f} | {peaks} | {date_of({**data, **r})} "
                             f"| {r.get('commit', data['commit'])} |")  # a row kept from an earlier run: its own
        return lines + self.source_list(files)

    def engines(self) -> list[str]:
        files = self.of_kind("engines")
        if not files:
            return []
        from isaacgym_envs.config.sim import SimConfig  # torch-free: the default the figures led to

        lines = ["## MuJoCo C engines: mujoco.batch against mujoco.rollout", "",
                 "`python -m benchmarks engines`: `physics=mujoco` with `mujoco_engine=batch` and `rollout` at the "
                 "same task, worlds, threads and randomization, both engines' tasks in one process timed in "
                 "alternating chunks (VecTask.step, median over chunks), and PPO runs alternated between the engines "
                 "(rl_games' fps total, median over runs). CPU s per 1000 env steps: the process's CPU time, which "
                 "time spent waiting for a core does not inflate; on a loaded machine it is the figure to compare. "
                 "batch/rollout: above 1, batch is faster (rates) or costs more CPU (CPU s).", "",
                 "| task | card | num_envs | threads | randomized | VecTask.step batch | rollout | batch/rollout "
                 "| CPU s/1000 steps batch | rollout | batch/rollout | PPO batch | PPO rollout "
                 "| PPO CPU s batch/rollout | commit |",
                 "|---|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
        faster, cheaper, cells = 0, 0, 0
        for data in files.values():
            by_cell: dict[tuple, dict] = {}
            for r in data.get("rows", []):
                by_cell.setdefault((r["task"], r["threads"], r["randomize"]), {})[r["engine"]] = r
            for (task, threads, randomize), pair in by_cell.items():
                b, r = pair.get("batch", {}), pair.get("rollout", {})

                def value(row: dict, key: str, spec: str) -> str:
                    return cell(row["error"][:80]) if "error" in row else fmt(row.get(key), spec)

                def ratio(key: str) -> str:
                    if b.get(key) and r.get(key):
                        return f"{b[key] / r[key]:.2f}"
                    return "-"

                if b.get("vectask_steps_per_s") and r.get("vectask_steps_per_s"):
                    cells += 1
                    faster += b["vectask_steps_per_s"] > r["vectask_steps_per_s"]
                    cheaper += b["cpu_s_per_1000_steps"] < r["cpu_s_per_1000_steps"]
                lines.append(f"| {task} | {data['card']} | {data['num_envs']:,} | {threads} "
                             f"| {'yes' if randomize else 'no'} "
                             f"| {value(b, 'vectask_steps_per_s', ',.0f')} | {value(r, 'vectask_steps_per_s', ',.0f')} "
                             f"| {ratio('vectask_steps_per_s')} | {value(b, 'cpu_s_per_1000_steps', '.4f')} "
                             f"| {value(r, 'cpu_s_per_1000_steps', '.4f')} | {ratio('cpu_s_per_1000_steps')} "
                             f"| {fmt(b.get('fps_total')) if 'fps_total' in b else 'not run'} "
                             f"| {fmt(r.get('fps_total')) if 'fps_total' in r else 'not run'} "
                             f"| {ratio('ppo_cpu_s')} | {data['commit']} |")
        notes = [f"{self.link(path)}: {cell(data['note'])}" for path, data in files.items() if data.get("note")]
        lines += [*(["", "How loaded the machine was: " + "; ".join(notes)] if notes else []),
                  "", f"Where both engines ran, batch stepped faster in {faster} of {cells} cells and used less CPU in "
                      f"{cheaper} of {cells}. The default this led to: `mujoco_engine={SimConfig.mujoco_engine}` "
                      f"(`isaacgym_envs/config/sim.py`; docs/performance.md \"Which physics engine\" says why)."]
        return lines + self.source_list(files)

    def peers(self) -> list[str]:
        from benchmarks.peer import table_section  # torch-free at import, as this page is

        return table_section(self.of_kind("peer"), self.link, versions_of)

    def runs_tables(self) -> list[str]:
        lines = ["## Training runs to a threshold", "", "Training-run summaries (`python -m benchmarks summarize` or "
                 "`parallel`): when the run first met its thresholds, all together and each alone, and where it "
                 "ended. Times are training time.", ""]
        if not self.runs:
            return [*lines, "No committed results."]
        lines += ["| run | card | overrides | epochs | training s | env steps | fps total (median) "
                  "| thresholds: first held at | at the end | date | commit |",
                  "|---|---|---|---:|---:|---:|---:|---|---|---|---|"]
        memory = ["", "## Long runs: memory and stability (the soak)", "", "Worlds reset as truncations for "
                  "non-finite values or buffer overflow over the whole run, and GPU memory (first epoch, last epoch, "
                  "min-max).", "", "| run | card | overrides | env steps | non-finite worlds | overflow worlds "
                  "| torch reserved MiB | card used MiB | date | commit |",
                  "|---|---|---|---:|---:|---:|---|---|---|---|"]
        for path, data in self.runs.items():
            for summary in data.get("jobs", [data]):
                head = (f"| {self.link(path)} | {data.get('card', NOT_RECORDED)} "
                        f"| {cell(summary.get('overrides', '-'))} ")
                tail = f"| {date_of(data)} | {data.get('commit', NOT_RECORDED)} |"
                lines.append(head + f"| {summary['epochs']:,} | {summary['training_time_s']:.0f} "
                             f"| {summary['env_steps']:,} | {fmt(summary.get('fps_total_median'))} "
                             f"| {thresholds(summary)} | {last_of(summary)} " + tail)
                health = summary["health_totals"]
                memory.append(head + f"| {summary['env_steps']:,} | {health['health/nonfinite_worlds']:.0f} "
                              f"| {health['health/overflow_worlds']:.0f} "
                              f"| {mib(summary.get('gpu/torch_reserved_mib'))} "
                              f"| {mib(summary.get('gpu/device_used_mib'))} " + tail)
        labels = {"what": "", "note": "", "command": "command as run then: ", "provenance": ""}
        notes = [f"- {self.link(path)}: {labels[key]}{cell(data[key])}" for path, data in self.runs.items()
                 for key in labels if data.get(key)]
        return lines + memory + (["", "Notes recorded with the runs:", "", *notes] if notes else [])

    def others(self) -> list[str]:
        known = {"throughput", "step_variants", "train_variants", "engines", "libraries", "cameras", "memory", "peer"}
        files = [path for path, data in self.files.items() if kind_of(path, data) not in known]
        if not files:
            return []
        return ["## Other result files", "", "Not tabulated here; see the files.", "",
                *(f"- {self.link(path)}: {self.files[path].get('card', self.files[path].get('host', ''))}, "
                  f"{date_of(self.files[path])}, commit {self.files[path].get('commit', NOT_RECORDED)}"
                  for path in files)]

    def render(self) -> str:
        head = ["# Benchmark results", "",
                "Generated by `python -m benchmarks table` from the JSON files under `benchmarks/results/`; do not "
                "edit it by hand. `tests/test_benchmark.py` fails when it is out of date with them. How to measure "
                "and what each option does: [docs/performance.md](../docs/performance.md). Figures from a CPU say "
                "nothing about a GPU; compare rows on the same card only."]
        sections = [self.throughput(), self.step_variants(), self.train_variants(), self.engines(), self.libraries(),
                    self.cameras(), self.memory(), self.peers(), self.runs_tables(), self.others()]
        return "\n".join(head + [line for s in sections if s for line in ["", *s]]) + "\n"


def kind_of(path: Path, data: dict) -> str:
    name = path.name
    if name.endswith("_train_variants.json"):
        return "train_variants"
    if name.endswith("_variants.json"):
        return "step_variants"
    if name.endswith("_rl_libraries.json"):
        return "libraries"
    if name.startswith("render_throughput_") and "render" in data:
        return "cameras"
    if data.get("benchmark") == "memory":
        return "memory"
    if data.get("benchmark") == "engines":
        return "engines"
    if data.get("benchmark") == "peer":
        return "peer"
    if "mujoco_c" in data:
        return "throughput"
    return "other"


def date_of(data: dict) -> str:
    return data.get("date") or "date not recorded"


def versions_of(data: dict) -> str:
    versions = data.get("versions")
    if not versions:
        return "versions not recorded"
    return "versions " + ", ".join(f"{k} {v}" for k, v in versions.items())


def cell(text) -> str:
    """Text safe inside a markdown table cell."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def fmt(value, spec: str = ",.0f") -> str:
    return NOT_RECORDED if value is None else format(value, spec)


def mib(stats: dict | None) -> str:
    if not stats:
        return NOT_RECORDED
    return f"{stats['first_epoch']:,.1f} -> {stats['last']:,.1f} ({stats['min']:,.1f}-{stats['max']:,.1f})"


def thresholds(summary: dict) -> str:
    if "first_each" not in summary:
        return "none set"
    def when(hit: dict | None) -> str:
        return "never" if hit is None else f"{hit['time_s']:.0f} s (epoch {hit['epoch']})"
    parts = [f"{cell(name)}: {when(hit)}" for name, hit in summary["first_each"].items()]
    if len(parts) > 1:
        parts.insert(0, f"all: {when(summary['first_all'])}")
    return "; ".join(parts)


def last_of(summary: dict) -> str:
    return ", ".join(f"{k} {v:.3g}" for k, v in summary["last"].items())


def render(results: Path = RESULTS, out: Path = ROOT / "benchmarks" / "RESULTS.md") -> str:
    """The RESULTS.md text for the JSON files under `results`, with links relative to `out`."""
    return Page(Path(results), Path(out)).render()


def main(argv: list[str]) -> None:
    args = parse_args(argv, DEFAULTS)
    out = Path(args["out"])
    text = render(Path(args["results"]), out)
    if args["check"] == "1":
        if not out.exists() or out.read_text() != text:
            sys.exit(f"error: {out} is out of date with {args['results']}: run python -m benchmarks table")
        print(f"{out} is up to date")
        return
    out.write_text(text)
    print(f"wrote {out}")
