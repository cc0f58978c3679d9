"""Rooms of at most a few hundred lines (docs/architecture.md): a module of isaacgym_envs/ past 500 lines holds two
concerns and is split, as vec_task.py, randomization.py and config.py were."""

from __future__ import annotations

from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "isaacgym_envs"
LIMIT = 500


def test_no_module_of_the_package_is_over_500_lines():
    sizes = {str(path.relative_to(PACKAGE)): len(path.read_text().splitlines()) for path in PACKAGE.rglob("*.py")}
    assert len(sizes) > 50, sizes  # the walk found the package
    assert {name: n for name, n in sizes.items() if n > LIMIT} == {}
