"""What the benchmarks share: key=value arguments, timing, building a task, and the card/date/versions/commit
stamped into every JSON file. Heavy modules (torch, the simulator) are imported inside the functions that need them,
so `table` and `summarize` start without them."""

from __future__ import annotations

import datetime
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results"


def read_rows(path: Path) -> list[dict]:
    """The rows of a metrics.jsonl (none where it is missing), up to a line still being written."""
    if not path.exists():
        return []
    rows = []
    for line in path.read_text().splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:  # a line being written
            break
    return rows


def parse_args(argv: list[str], defaults: dict[str, str]) -> dict[str, str]:
    """key=value arguments over `defaults`; an unknown key or a missing `=` exits with the allowed keys.
    device=auto becomes cuda:0 where CUDA is available, else cpu."""
    args = dict(defaults)
    for item in argv:
        key, sep, value = item.partition("=")
        if not sep or key not in args:
            sys.exit(f"error: unknown argument {item!r}; allowed: {', '.join(f'{k}=' for k in args)}")
        args[key] = value
    if args.get("device") == "auto":
        import torch

        args["device"] = "cuda:0" if torch.cuda.is_available() else "cpu"
    return args


def check_choices(kind: str, names: list[str], allowed) -> None:
    """Exit with one line if a name is not in `allowed`."""
    unknown = [name for name in names if name not in allowed]
    if unknown:
        sys.exit(f"error: unknown {kind} {unknown}; allowed: {', '.join(allowed)}")


def synchronize(device: str) -> None:
    if device.startswith("cuda"):
        import torch

        torch.cuda.synchronize()


def timed(fn, repeats: int, device: str) -> float:
    """Seconds per call of fn over `repeats` calls after one warm-up call, synchronised at both ends."""
    fn()
    synchronize(device)
    start = time.perf_counter()
    for _ in range(repeats):
        fn()
    synchronize(device)
    return (time.perf_counter() - start) / repeats


def make_task(name: str, num_envs: int, device: str, randomize: bool = False, physics: str = "warp",
              terrain: str = "flat", extra: tuple[str, ...] = (), **sim: bool):
    """The task as `cfg/task/<name>.yaml` configures it, with `num_envs` worlds and `task.sim` overrides `sim`, on
    `physics` (MuJoCo Warp unless asked: most benchmarks measure its step variants), `terrain` ground and `extra`
    command-line overrides."""
    import isaacgym_envs

    overrides = [f"randomize={randomize}", f"physics={physics}",
                 *(f"task.sim.{key}={value}" for key, value in sim.items()), *extra]
    if terrain != "flat":  # tasks without a floor have no task.terrain entry
        overrides.append(f"task.terrain.type={terrain}")
    return isaacgym_envs.make(task=name, num_envs=num_envs, sim_device=device, rl_device=device, seed=0,
                              overrides=overrides)


def card_name(device: str) -> str:
    if device.startswith("cuda"):
        import torch

        return torch.cuda.get_device_name(torch.device(device))
    return f"CPU ({platform.processor() or platform.machine()}, {os.cpu_count()} threads)"


def card_slug(card: str) -> str:
    """A card name as a file-name part: "NVIDIA H100 80GB HBM3" -> "NVIDIA_H100_80GB_HBM3"."""
    return card.replace(" ", "_").replace("/", "_").replace("(", "").replace(")", "").replace(",", "")


def commit() -> str:
    if os.environ.get("BENCH_COMMIT"):  # set where the tree has no .git (e.g. a copied checkout)
        return os.environ["BENCH_COMMIT"]
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True).stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def versions() -> dict[str, str]:
    import mujoco
    import mujoco_warp
    import torch
    import warp

    return {"mujoco": mujoco.__version__, "mujoco_warp": getattr(mujoco_warp, "__version__", "unknown"),
            "warp": warp.__version__, "torch": torch.__version__, "python": platform.python_version()}


def utc_date() -> str:
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def stamp(device: str) -> dict:
    """The fields every result carries: device, card, date (UTC), commit, versions."""
    return {"device": device, "card": card_name(device),
            "date": utc_date(), "commit": commit(), "versions": versions()}


def write_result(result: dict, out_dir: str, suffix: str = "") -> Path:
    """Write `result` (with "task" and "card") as <out_dir>/<task>_<card><suffix>.json and say where."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{result['task']}_{card_slug(result['card'])}{suffix}.json"
    path.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {path}")
    return path
