"""Which file each config group came from, so that an error names the file the bad value is in.

Hydra records its choice per group (`hydra.runtime.choices`: task=IgeAnt, train=IgeAntPPO, hydra/launcher=basic, ...)
and the folders it searched, in order (`hydra.runtime.config_sources`: the package's cfg/, then every `-cd` /
`config_dirs` folder). The file of a group is the first `<folder>/<group>/<choice>.yaml` there is, as Hydra found it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

PROJECT_DIR = Path(__file__).resolve().parent.parent


def shown_path(path: Path) -> str:
    """A file of this project as `cfg/task/Ant.yaml`; any other file relative to the working dir when it is below
    it, else absolute (a `-cd` folder elsewhere)."""
    path = path.resolve()
    for base in (PROJECT_DIR, Path.cwd().resolve()):
        if path.is_relative_to(base):
            return str(path.relative_to(base))
    return str(path)


def chosen_files(hydra_cfg: Any) -> dict[str, str]:
    """group -> the file of its chosen option ('' -> the primary config.yaml), from a composed `hydra` node."""
    runtime = hydra_cfg.runtime
    folders = [Path(str(source.path)) for source in runtime.config_sources if source.schema == "file"]
    files: dict[str, str] = {}
    for group, choice in runtime.choices.items():
        if choice is None:
            continue
        for folder in folders:
            path = folder / str(group) / f"{choice}.yaml"
            if path.is_file():
                files[str(group)] = shown_path(path)
                break
    config_name = hydra_cfg.job.get("config_name") or "config"
    for folder in folders:
        if (folder / f"{config_name}.yaml").is_file():
            files[""] = shown_path(folder / f"{config_name}.yaml")
            break
    return files


def job_files() -> dict[str, str]:
    """`chosen_files` of the running Hydra job (train.py's), or {} outside one."""
    from hydra.core.hydra_config import HydraConfig

    if not HydraConfig.initialized():
        return {}
    return chosen_files(HydraConfig.get())
