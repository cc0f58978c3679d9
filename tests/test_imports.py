"""Imports run one way, from the entry points down to the simulation (docs/architecture.md): the package's modules
form no import cycle, deferred imports inside functions and imports under TYPE_CHECKING included, and config
validation imports no task and no RL library (it reads `isaacgym_envs.registry`, which they fill)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import networkx as nx

PACKAGE = Path(__file__).resolve().parent.parent / "isaacgym_envs"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(tree: ast.AST, modules: set[str]):
    """Names of package modules a module imports anywhere: in functions and under `if TYPE_CHECKING:` too (a type
    annotation that needs a module above is a dependency on it all the same)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names if alias.name in modules)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module in modules:
            submodules = [f"{node.module}.{alias.name}" for alias in node.names]
            found = [name for name in submodules if name in modules]
            # `from pkg import submodule` runs pkg/__init__ too, but depends on the submodule
            yield from found if found else [node.module]


def import_graph() -> nx.DiGraph:
    paths = {_module_name(path): path for path in PACKAGE.rglob("*.py")}
    graph = nx.DiGraph()
    graph.add_nodes_from(paths)
    for name, path in paths.items():
        if name == "isaacgym_envs":  # the package root is the users' facade: `make`/`compose` load on first use
            continue
        for target in _imports(ast.parse(path.read_text()), set(paths)):
            if target != name:
                graph.add_edge(name, target)
    return graph


def test_no_import_cycles():
    cycles = [sorted(group) for group in nx.strongly_connected_components(import_graph()) if len(group) > 1]
    assert cycles == [], f"import cycles: {cycles}"


def test_config_validation_imports_no_task_and_no_rl_library():
    reachable = nx.descendants(import_graph(), "isaacgym_envs.config")
    assert not {m for m in reachable if m.startswith(("isaacgym_envs.tasks", "isaacgym_envs.rl"))}, reachable


def test_validating_a_config_leaves_torch_and_the_simulator_unloaded_until_the_task_is_resolved():
    """A train-config mistake is one line before torch, rl_games or the simulator load: the check is registered as an
    entry point and the task module is imported only after the top-level and train keys passed."""
    code = """
import sys
from isaacgym_envs.api import compose
from isaacgym_envs.utils.errors import ConfigError
try:
    compose(["task=Ant", "train.params.config.learning_rate=fast"])
except ConfigError as error:
    print(error)
print(sorted(m for m in ("torch", "rl_games", "mujoco_warp", "warp", "isaacgym_envs.tasks.ant") if m in sys.modules))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.splitlines()
    assert out[0].startswith("train.params.config.learning_rate='fast' is not allowed: it must be a number"), out
    assert out[1] == "[]", out


def test_a_task_registered_from_outside_the_package_is_built_by_name(tmp_path, monkeypatch):
    from isaacgym_envs import registry
    from isaacgym_envs.tasks.cartpole import Cartpole

    monkeypatch.setitem(registry.TASKS, "MyCartpole", "isaacgym_envs.tasks.cartpole:Cartpole")
    assert registry.task_class("MyCartpole") is Cartpole
    monkeypatch.setitem(registry.TASKS, "Broken", "isaacgym_envs.tasks.cartpole:NoSuchClass")
    from isaacgym_envs.utils.errors import ConfigError

    try:
        registry.task_class("Broken")
    except ConfigError as error:
        assert str(error) == ("task.class='isaacgym_envs.tasks.cartpole:NoSuchClass' (cfg/task/Broken.yaml): "
                              "isaacgym_envs.tasks.cartpole has no NoSuchClass")
    else:
        raise AssertionError("an unknown class must be a ConfigError")


def test_randomization_sees_no_task():
    """The randomization package takes its inputs explicitly (simulation, model, generator, observation slices, action
    spec): none of its modules imports a task module, not even under TYPE_CHECKING or inside a function."""
    found = []
    for path in sorted((PACKAGE / "randomization").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [alias.name for alias in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            found += [f"{path.name}: {name}" for name in names if name.startswith("isaacgym_envs.tasks")]
    assert found == []


def test_the_config_package_and_the_engine_choices_import_no_torch_and_no_simulator():
    """config/ and the engine choices it shares with sim/ (utils/engines.py) stay torch-free, so a config mistake is
    one line before the heavy imports."""
    code = """
import sys
import isaacgym_envs.config, isaacgym_envs.utils.engines
print(sorted(m for m in ("torch", "mujoco", "mujoco_warp", "warp", "numpy") if m in sys.modules))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.splitlines()
    assert out == ["[]"], out
