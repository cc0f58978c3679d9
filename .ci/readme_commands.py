"""Print the README's fresh-machine commands, one per line: the bash blocks under its "## Fresh machine" heading
that train (the first) and run the tests (the second). `.ci/run` executes exactly these, so CI and the README
cannot drift apart. Standard library only: it runs before any venv exists."""

from __future__ import annotations

import sys
from pathlib import Path

HEADING = "## Fresh machine"
COUNT = 2  # the main job, then the tests


def fresh_machine_commands(readme: str) -> list[str]:
    """The first COUNT ```bash blocks of the section whose heading starts with HEADING, each as one line."""
    lines = readme.splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith(HEADING)), None)
    if start is None:
        raise SystemExit(f"error: README.md has no '{HEADING}' section")
    commands, block = [], None
    for line in lines[start + 1:]:
        if line.startswith("## "):
            break
        if block is None and line.strip() == "```bash":
            block = []
        elif block is not None and line.strip().startswith("```"):
            commands.append(" ".join(part.rstrip("\\").strip() for part in block if part.strip()))
            block = None
            if len(commands) == COUNT:
                return commands
        elif block is not None:
            block.append(line)
    raise SystemExit(f"error: README.md's '{HEADING}' section has {len(commands)} bash blocks, not {COUNT}")


if __name__ == "__main__":
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "README.md")
    print("\n".join(fresh_machine_commands(path.read_text())))
