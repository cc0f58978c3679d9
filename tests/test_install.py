"""The README's install works on a fresh machine as it is: extras with names an old pip reads, every suggested
`.[extra]` declared in setup.py, and CI running exactly the README's two fresh-machine commands."""

from __future__ import annotations

import ast
import re
import subprocess
import sys

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / ".ci"))
from readme_commands import fresh_machine_commands  # noqa: E402


def declared_extras() -> set[str]:
    tree = ast.parse((ROOT / "setup.py").read_text())
    call = next(n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "setup")
    extras = next(k.value for k in call.keywords if k.arg == "extras_require")
    return {ast.literal_eval(key) for key in extras.keys}


def suggested_extras() -> list[tuple[str, str]]:
    """(file, extra) for every `.[a,b]` install the README, the docs and the package's messages suggest."""
    found = []
    files = [ROOT / "README.md", *(ROOT / "docs").glob("*.md"), *(ROOT / "isaacgym_envs").rglob("*.py"),
             ROOT / "benchmarks" / "libraries.py"]
    for path in files:
        for group in re.findall(r"\.\[([\w,\-.]+)\]", path.read_text()):
            found += [(path.name, extra) for extra in group.split(",")]
    return found


def test_extras_have_no_name_for_an_old_pip_to_normalise():
    extras = declared_extras()
    assert {"rslrl", "skrl", "test", "sweep"} <= extras
    for name in extras:  # pip < 23.3 compares `.[rsl_rl]` with the metadata's normalised `rsl-rl` and misses it
        assert re.fullmatch(r"[a-z0-9]+", name), name


def test_every_suggested_install_names_a_declared_extra():
    extras = declared_extras()
    suggested = suggested_extras()
    assert ("README.md", "rslrl") in suggested and ("rslrl.py", "rslrl") in suggested
    for where, extra in suggested:
        assert extra in extras, f"{where} suggests .[{extra}]; setup.py declares {sorted(extras)}"


def test_ci_runs_exactly_the_readme_fresh_machine_commands():
    main, tests = fresh_machine_commands((ROOT / "README.md").read_text())
    assert main.endswith("python train.py task=Cartpole headless=True") and "pip install -e ." in main
    assert "python -m pytest -q tests" in tests and "--target build/skrl14" in tests and "rslrl" in tests
    proc = subprocess.run(["bash", str(ROOT / ".ci" / "run"), "--print"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == [f"+ {main}", f"+ {tests}"]
    code = [line for line in (ROOT / ".ci" / "run").read_text().splitlines() if not line.lstrip().startswith("#")]
    assert not any("pip " in line for line in code)  # no install of its own beside the README's (no pip upgrade)


def test_readme_commands_reader_finds_its_section():
    text = "# x\n\n## Fresh machine: two commands\n\n```bash\na \\\n  b\n```\n\ntext\n\n```bash\nc\n```\n## Next\n"
    assert fresh_machine_commands(text) == ["a b", "c"]
    with pytest.raises(SystemExit, match="has 1 bash blocks, not 2"):
        fresh_machine_commands("## Fresh machine\n```bash\na\n```\n## Next\n```bash\nb\n```\n")
