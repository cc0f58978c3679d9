"""Doc-test: the fenced shell commands of README.md and docs/*.md run on the CPU at tiny sizes.

Tagging. Every fenced ```bash block (also sh, shell, console, zsh) must follow, with only blank lines between, one
HTML comment (GitHub does not render it):

    <!-- doctest: run [KEY=VALUE ...] [rc=N] [expect="TEXT"] -->   run each command of the block, in order
    <!-- doctest: skip REASON -->                                    never run it; the reason is required

An untagged block, a tag with no block after it, or a command line in a block of another language fails
`test_every_shell_block_is_tagged`, so a new command cannot slip in untested.

run: each line of the block is one command (`\\` continues a line, `#` starts a comment). Each KEY=VALUE of the tag
replaces the command's argument with the same key, or is appended: that is how a 4096-env GPU command becomes a
tiny CPU one (`num_envs=8 max_iterations=2`). `rc=N` is the expected exit status (default 0) and `expect="TEXT"` text
the output must contain; `{tmp}` in a tag value is a fresh temporary directory. The test always sets, for
`train.py`: `sim_device=cpu rl_device=cpu headless=True` and a run dir under a temporary `runs/` (`hydra.run.dir`,
or `hydra.sweep.dir` with -m; never the checkout's runs/); for `python -m isaacgym_envs.check`: `sim_device=cpu
rl_device=cpu`; and WANDB_MODE=offline for all. Placeholders in a run block: `runs/<run>` is the newest run dir of
the same page that holds checkpoints (`nn/`), `runs/<experiment>/` (a plain name) the page's newest run of that
experiment, `runs/<sweep>` the page's newest sweep dir, and any other `<...>` in
an argument is a wildcard that must match an existing path (the newest match is taken).

Cost: all run commands execute in one Python process (`python tests/test_docs.py --run SPEC RESULTS`), in page
order (README.md, then docs/*.md by name), as a multirun's jobs do, so the imports are paid once: `python train.py`,
`python SCRIPT.py` and `python -m MODULE` through runpy, anything else through bash. `-k <page>` runs the commands
of the selected pages only (e.g. `python -m pytest -q tests/test_docs.py -k sweeps`).

skip: for commands CI cannot run (a SLURM or multi-node Ray cluster, several GPUs, installs that CI's .ci/run
itself does, servers, uploads). A skipped `train.py` command is still composed by Hydra and validated (with the
first value of each sweep), so a renamed or misspelled key in it fails too.

Generated tables: docs/tasks.md's observation and reward tables and docs/configuration.md's key tables (between
`<!-- generated: WHAT -->` and `<!-- end generated -->`) are checked against the code and cfg/config.yaml;
`python tests/test_docs.py --write` rewrites them from there, keeping each row's hand-written meaning.
"""

from __future__ import annotations

import glob
import json
import os
import re
import runpy
import shlex
import subprocess
import sys
import tempfile
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SHELL_LANGUAGES = {"bash", "sh", "shell", "console", "zsh"}
TAG = re.compile(r"^<!--\s*doctest:\s*(?P<mode>\S+)\s*(?P<rest>.*?)\s*-->$")
FENCE = re.compile(r"^ {0,3}(```+|~~~+)\s*([\w+-]*)")
COMMAND_START = re.compile(r"^\s*(\$ |python3? |pip |bash |torchrun |ray |tensorboard |wandb )")
ENV_ASSIGNMENT = re.compile(r"^[A-Z_][A-Z0-9_]*=")
RUNNER_TIMEOUT_S = 900


@dataclass
class Block:
    page: str  # path relative to ROOT
    line: int  # line of the opening fence (1-based)
    language: str
    text: str
    tag: str | None  # the tag's mode: run or skip; None: untagged
    tag_args: str = ""
    problems: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        return f"{self.page}:{self.line}"

    def commands(self) -> list[str]:
        """Command lines: `\\` continuations joined, comment-only and blank lines dropped."""
        lines, current = [], ""
        for raw in self.text.splitlines():
            if raw.rstrip().endswith("\\"):
                current += raw.rstrip()[:-1] + " "
                continue
            current += raw
            if shlex.split(current, comments=True):
                lines.append(current.strip())
            current = ""
        return lines


def parse_page(path: Path) -> list[Block]:
    """Every fenced block of a Markdown page, with the doctest tag that precedes it."""
    page = str(path.relative_to(ROOT))
    lines = path.read_text().splitlines()
    blocks, pending, i = [], None, 0  # pending: (line, mode, args) of a tag not yet used
    while i < len(lines):
        line = lines[i]
        tag = TAG.match(line.strip())
        fence = FENCE.match(line)
        if tag:
            if pending:
                blocks.append(Block(page, pending[0], "", "", None, problems=["a doctest tag with no block after it"]))
            pending = (i + 1, tag["mode"], tag["rest"])
        elif fence:
            marker, language = fence.group(1), fence.group(2).lower()
            end = next((j for j in range(i + 1, len(lines)) if lines[j].strip().startswith(marker)), len(lines))
            block = Block(page, i + 1, language, "\n".join(lines[i + 1:end]), None)
            if language in SHELL_LANGUAGES:
                if pending:
                    block.tag, block.tag_args = pending[1], pending[2]
                    if block.tag not in ("run", "skip"):
                        block.problems.append(f"unknown doctest mode {block.tag!r}; allowed: run, skip")
                    if block.tag == "skip" and not block.tag_args:
                        block.problems.append("a skip tag needs a reason: <!-- doctest: skip REASON -->")
                else:
                    block.problems.append("untagged shell block: put <!-- doctest: run ... --> or "
                                          "<!-- doctest: skip REASON --> before it")
            else:
                if pending:
                    block.problems.append(f"a doctest tag before a ```{language} block (only shell blocks run)")
                if language != "python" and any(COMMAND_START.match(text) for text in block.text.splitlines()):
                    block.problems.append("a command in a non-shell block: put commands in a tagged ```bash block "
                                          "(and their output in a ```text block)")
            pending = None
            blocks.append(block)
            i = end
        elif line.strip():
            if pending:
                blocks.append(Block(page, pending[0], "", "", None, problems=["a doctest tag with no block after it"]))
            pending = None
        i += 1
    if pending:
        blocks.append(Block(page, pending[0], "", "", None, problems=["a doctest tag with no block after it"]))
    return blocks


def all_blocks() -> list[Block]:
    return [block for page in PAGES for block in parse_page(page)]


# ---- turning a documented command into the one that runs -----------------------------------------------------------


@dataclass
class Command:
    block: str  # Block.name
    page: str
    line: str  # as documented
    kind: str  # train, module, script or shell
    env: dict[str, str]
    target: str  # train.py, the module or the script
    args: list[str]
    rc: int
    expect: str


def argument_key(arg: str) -> str | None:
    """`+task.env.x=1` -> `task.env.x`; None for flags and positional arguments."""
    if "=" not in arg or arg.startswith("-"):
        return None
    return arg.split("=", 1)[0].lstrip("+~")


def with_overrides(args: list[str], overrides: list[str]) -> list[str]:
    """Replace each argument whose key an override names, append the others."""
    args = list(args)
    for override in overrides:
        key = argument_key(override)
        spots = [i for i, arg in enumerate(args) if argument_key(arg) == key]
        if spots:
            args[spots[0]] = override
            for i in reversed(spots[1:]):
                del args[i]
        else:
            args.append(override)
    return args


def parse_tag_args(text: str) -> tuple[list[str], int, str]:
    """(overrides, expected exit status, expected output text) of a run tag."""
    overrides, rc, expect = [], 0, ""
    for token in shlex.split(text):
        if token.startswith("rc="):
            rc = int(token[3:])
        elif token.startswith("expect="):
            expect = token[len("expect="):]
        elif "=" in token:
            overrides.append(token)
        else:
            raise ValueError(f"doctest tag argument {token!r} is not KEY=VALUE, rc=N or expect=TEXT")
    return overrides, rc, expect


def split_command(line: str) -> tuple[dict[str, str], str, str, list[str]]:
    """(env, kind, target, args) of one documented command line."""
    tokens = shlex.split(line, comments=True)
    env = {}
    while tokens and ENV_ASSIGNMENT.match(tokens[0]):
        key, value = tokens.pop(0).split("=", 1)
        env[key] = value
    if tokens and tokens[0] in ("python", "python3") and len(tokens) > 1:
        if tokens[1] == "-m" and len(tokens) > 2:
            return env, "module", tokens[2], tokens[3:]
        if tokens[1].endswith("train.py"):
            return env, "train", tokens[1], tokens[2:]
        if tokens[1].endswith(".py"):
            return env, "script", tokens[1], tokens[2:]
    return env, "shell", "", tokens


def run_commands(block: Block) -> list[Command]:
    overrides, rc, expect = parse_tag_args(block.tag_args)
    commands = []
    for line in block.commands():
        env, kind, target, args = split_command(line)
        if kind == "shell" and overrides:
            raise ValueError(f"{block.name}: tag overrides apply to python commands only, not to {line!r}")
        commands.append(Command(block.name, block.page, line, kind, env, target, with_overrides(args, overrides),
                                rc, expect))
    return commands


# ---- the runner: one process, every run command in order ---------------------------------------------------------


class PageState:
    """Run and sweep dirs made so far by one page's commands, for its `runs/<run>` and `runs/<sweep>`."""

    def __init__(self) -> None:
        self.runs: list[Path] = []
        self.sweeps: list[Path] = []

    def newest_run(self) -> Path:
        trained = [run for run in self.runs if (run / "nn").is_dir()]
        if not trained:
            raise LookupError("runs/<run>: no earlier command on this page wrote checkpoints")
        return trained[-1]

    def newest_run_of(self, experiment: str) -> Path:
        """For `runs/<experiment>/...`, train.py's link to that experiment's newest run (the link itself is made
        only for run dirs that Hydra names, not for the explicit `hydra.run.dir` this runner passes)."""
        trained = [run for run in self.runs if (run / "nn").is_dir() and run.name.startswith(experiment + "_")]
        if not trained:
            raise LookupError(f"runs/{experiment}: no earlier command on this page trained experiment {experiment}")
        return trained[-1]

    def newest_sweep(self) -> Path:
        if not self.sweeps:
            raise LookupError("runs/<sweep>: no earlier sweep on this page")
        return self.sweeps[-1]


def resolve_placeholders(args: list[str], state: PageState) -> list[str]:
    resolved = []
    for arg in args:
        if "runs/<run>" in arg:
            arg = arg.replace("runs/<run>", str(state.newest_run()))
        if "runs/<sweep>" in arg:
            arg = arg.replace("runs/<sweep>", str(state.newest_sweep()))
        arg = re.sub(r"(?<![\w/.])runs/(\w+)/", lambda m: f"{state.newest_run_of(m[1])}/", arg)
        if re.search(r"<[^<>]+>", arg):
            key, sep, value = arg.partition("=") if argument_key(arg) else ("", "", arg)
            pattern = re.sub(r"<[^<>]+>", "*", value)
            matches = glob.glob(pattern if os.path.isabs(pattern) else str(ROOT / pattern))
            if not matches:
                raise LookupError(f"{arg}: no path matches {pattern}")
            arg = key + sep + max(matches, key=os.path.getmtime)
        resolved.append(arg)
    return resolved


def prepared_args(command: Command, state: PageState, tmp: Path, number: int) -> list[str]:
    """The arguments that run: placeholders resolved, `{tmp}` filled, CPU and run-dir settings forced."""
    args = [arg.replace("{tmp}", tempfile.mkdtemp(dir=tmp)) for arg in command.args]
    args = resolve_placeholders(args, state)
    if command.kind == "train":
        values = {argument_key(a): a.split("=", 1)[1] for a in args if argument_key(a)}
        forced = ["sim_device=cpu", "rl_device=cpu", "headless=True"]
        if "-m" in args or "--multirun" in args:
            run_dir = tmp / "runs" / f"sweep_{number}"
            state.sweeps.append(run_dir)
            forced.append(f"hydra.sweep.dir={run_dir}")
        else:
            experiment = values.get("experiment") or values.get("task", "Cartpole")
            run_dir = tmp / "runs" / f"{experiment}_doc{number}"  # checkpoint=auto looks for <experiment>_*
            state.runs.append(run_dir)
            forced.append(f"hydra.run.dir={run_dir}")
        args = with_overrides(args, forced)
    elif command.kind == "module" and command.target == "isaacgym_envs.check":
        args = with_overrides(args, ["sim_device=cpu", "rl_device=cpu"])
    return args


def execute(command: Command, args: list[str], log_path: Path) -> int:
    """Run one command in this process (shell commands in bash), its output to `log_path`; its exit status."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    saved_env = dict(os.environ)
    with open(log_path, "w") as log:
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
        os.environ.update(command.env)
        try:
            if "isaacgym_envs.sweep" in sys.modules:  # the last multirun's outcome sets train.py's exit status
                sys.modules["isaacgym_envs.sweep"]._failed_jobs = None
                sys.modules["isaacgym_envs.sweep"]._open_sweep = None
            if command.kind == "shell":
                return subprocess.run(["bash", "-c", shlex.join(args)], cwd=ROOT).returncode
            if command.kind == "module":
                sys.argv = [command.target, *args]
                runpy.run_module(command.target, run_name="__main__", alter_sys=True)
            else:
                sys.argv = [command.target, *args]
                runpy.run_path(str(ROOT / command.target), run_name="__main__")
            return 0
        except SystemExit as done:
            code = done.code
            if code is None or isinstance(code, int):
                return code or 0
            print(code, file=sys.stderr)
            return 1
        except Exception:
            traceback.print_exc()
            return 1
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.environ.clear()
            os.environ.update(saved_env)


def runner_main(spec_path: str, results_path: str) -> None:
    """`python tests/test_docs.py --run SPEC RESULTS`: run SPEC's commands in order, write their outcomes."""
    sys.path.insert(0, str(ROOT))  # this checkout's isaacgym_envs, as `python train.py` from the root gets it
    os.chdir(ROOT)
    os.environ["WANDB_MODE"] = "offline"
    spec = json.loads(Path(spec_path).read_text())
    tmp = Path(spec["tmp"])
    states: dict[str, PageState] = {}
    results = []
    for number, item in enumerate(spec["commands"]):
        command = Command(**item)
        state = states.setdefault(command.page, PageState())
        log_path = tmp / f"command_{number}.log"
        start = time.perf_counter()
        try:
            args = prepared_args(command, state, tmp, number)
        except LookupError as error:
            log_path.write_text(f"{error}\n")
            rc, args = -1, command.args
        else:
            rc = execute(command, args, log_path)
        results.append({"rc": rc, "args": args, "log": str(log_path), "seconds": time.perf_counter() - start})
        Path(results_path).write_text(json.dumps(results))


# ---- tests -----------------------------------------------------------------------------------------------------

BLOCKS = all_blocks()
RUN_BLOCKS = [b for b in BLOCKS if b.tag == "run" and not b.problems]
SKIP_BLOCKS = [b for b in BLOCKS if b.tag == "skip" and not b.problems]


def test_every_shell_block_is_tagged():
    problems = [f"{block.name}: {problem}" for block in BLOCKS for problem in block.problems]
    assert not problems, "\n".join(problems)
    assert RUN_BLOCKS, "no doctest: run blocks found"
    for block in RUN_BLOCKS:
        run_commands(block)  # the tag's arguments parse and fit the commands


@pytest.fixture(scope="module")
def doc_runs(request, tmp_path_factory):
    """The run commands of every page with a selected block (all of a page: its placeholders need its earlier
    commands), run once in one process: {block name: [(command, result), ...]}."""
    tmp = tmp_path_factory.mktemp("docs")
    pages = {item.callspec.params["block"].page for item in request.session.items
             if getattr(item, "originalname", "") == "test_documented_commands_run"}
    commands = [command for block in RUN_BLOCKS if block.page in pages for command in run_commands(block)]
    spec, results_path = tmp / "spec.json", tmp / "results.json"
    spec.write_text(json.dumps({"tmp": str(tmp), "commands": [asdict(c) for c in commands]}))
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, __file__, "--run", str(spec), str(results_path)], cwd=ROOT,
                          capture_output=True, text=True, timeout=RUNNER_TIMEOUT_S)
    results = json.loads(results_path.read_text()) if results_path.exists() else []
    print(f"doc-test: {len(results)} commands in {time.perf_counter() - start:.0f} s")
    for command, result in zip(commands, results):
        print(f"  {result['seconds']:6.1f} s  rc={result['rc']}  {command.block}  {command.line}")
    assert len(results) == len(commands), f"the runner stopped early (rc {proc.returncode}):\n{proc.stderr[-3000:]}"
    by_block: dict[str, list] = {}
    for command, result in zip(commands, results):
        by_block.setdefault(command.block, []).append((command, result))
    return by_block


@pytest.mark.parametrize("block", RUN_BLOCKS, ids=lambda b: b.name)
def test_documented_commands_run(block, doc_runs):
    for command, result in doc_runs[block.name]:
        output = Path(result["log"]).read_text(errors="replace")
        shown = f"{command.line}\n  ran as: {' '.join(result['args'])}\n  output:\n{output[-3000:]}"
        assert result["rc"] == command.rc, f"exit status {result['rc']}, expected {command.rc}: {shown}"
        assert command.expect in output, f"output lacks {command.expect!r}: {shown}"


def first_sweep_values(args: list[str]) -> list[str]:
    """One job's overrides of a sweep: the first value of each swept argument."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parser = OverridesParser.create()
    single = []
    for arg in args:
        override = parser.parse_override(arg)
        if override.is_sweep_override():
            arg = f"{arg.split('=', 1)[0]}={next(override.sweep_string_iterator())}"
        single.append(arg)
    return single


SKIPPED_TRAIN = [(b, line) for b in SKIP_BLOCKS for line in b.commands() if "train.py" in line]


@pytest.mark.parametrize("block,line", SKIPPED_TRAIN, ids=[f"{b.name}:{i}" for i, (b, _) in enumerate(SKIPPED_TRAIN)])
def test_skipped_train_commands_compose_and_validate(block, line):
    from omegaconf import open_dict

    import isaacgym_envs.sweep  # noqa: F401  (registers the resolvers that cfg/hydra/launcher uses)
    from isaacgym_envs.api import compose_config
    from isaacgym_envs.config import validate_config

    tokens = shlex.split(line, comments=True)
    args = [a for a in tokens[next(i for i, t in enumerate(tokens) if t.endswith("train.py")) + 1:]
            if not a.startswith("-")]
    cfg = compose_config(first_sweep_values(args), return_hydra_config=True)
    with open_dict(cfg):
        del cfg["hydra"]
    validate_config(cfg)


# ---- generated tables: docs/tasks.md and docs/configuration.md, from the code -----------------------------------

GENERATED_PAGES = [ROOT / "docs" / "tasks.md", ROOT / "docs" / "configuration.md", ROOT / "docs" / "legged.md"]
GENERATED = re.compile(r"<!-- generated: (?P<what>[^>]+?) -->\n(?P<body>.*?)<!-- end generated -->", re.S)


def docstring_layout(cls: type) -> list[tuple[str, int]]:
    """(name, size) from a class docstring's `Observations (N): name size, name size, ...` (size 1 if omitted)."""
    doc = " ".join((cls.__doc__ or "").split())
    found = re.search(r"Observations \((\d+)\): (.*?)\. Actions?\b", doc)
    assert found, f"{cls.__name__}'s docstring has no 'Observations (N): ...' list"
    items = re.split(r",\s*(?![^\[]*\])", found.group(2))  # commas outside [...]
    layout = []
    for item in items:
        parts = re.fullmatch(r"(.*?)(?:\s+(\d+))?", item.strip())
        layout.append((parts.group(1), int(parts.group(2) or 1)))
    assert sum(size for _, size in layout) == int(found.group(1)), f"{cls.__name__}: sizes do not add up"
    return layout


def observation_layouts() -> dict[str, list[tuple[str, int]]]:
    """Each task's observation terms in order, from its named layout (its docstring's list where it has none)."""
    from isaacgym_envs.tasks.ant import Ant
    from isaacgym_envs.tasks.anymal import Anymal
    from isaacgym_envs.tasks.anymal_terrain import AnymalTerrain
    from isaacgym_envs.tasks.cartpole import Cartpole
    from isaacgym_envs.tasks.humanoid import Humanoid
    from isaacgym_envs.tasks.shadow_hand import OBSERVATION_TERMS

    layouts = {}
    from isaacgym_envs.tasks.g1 import G1
    from isaacgym_envs.tasks.go1 import Go1

    for cls in (Cartpole, Ant, Humanoid, Anymal, AnymalTerrain, Go1, G1):
        layout = getattr(cls, "obs_layout", None)
        layouts[cls.__name__] = list(layout) if layout else docstring_layout(cls)
    layouts["ShadowHand"] = list(OBSERVATION_TERMS.items())
    from isaacgym_envs.tasks.franka_cabinet import FrankaCabinet

    layouts["FrankaCabinet"] = list(FrankaCabinet.obs_layout)
    # FrankaCubeStack's layout depends on controlType: osc's, with joint_tor's last term (all joints) after it
    layouts["FrankaCubeStack"] = [("cube_a_quat", 4), ("cube_a_pos", 3), ("cube_a_to_cube_b_pos", 3), ("eef_pos", 3),
                                  ("eef_quat", 4), ("q_gripper", 2)]
    return layouts


def reward_terms() -> dict[str, list[str]]:
    """Each task's reward term names, from its reward function called on tiny tensors (logged as rewards/<name>)."""
    import torch

    from isaacgym_envs.tasks import ant, anymal, anymal_terrain, cartpole, g1, humanoid, shadow_hand

    n, z = 2, torch.zeros
    quat = torch.tensor([[1.0, 0.0, 0.0, 0.0]] * n)
    cart, _ = cartpole.cartpole_reward(z(n), z(n), z(n), z(n), cartpole.CartpoleEnvConfig())
    ant_terms, _ = ant.ant_reward(z(n), z(n), z(n), z(n, 8), z(n, 8), z(n, 8), z(n), ant.AntEnvConfig())
    walk = humanoid.compute_locomotion_reward(z(n, 3), z(n, 3), z(n) + 1.0, z(n, 21))
    assert [k for k in walk if k not in ("total_reward", "fallen", "done")] == list(humanoid.REWARD_COMPONENTS)
    hand, _, _ = shadow_hand.shadow_hand_reward(z(n, 3), quat, z(n, 3), quat, z(n, 20),
                                                shadow_hand.ShadowHandEnvConfig())
    legged = anymal.anymal_reward(z(n, 3), z(n, 3), z(n, 3), z(n, 12), lin_vel_xy_scale=1.0, ang_vel_z_scale=1.0,
                                  torque_scale=-1.0)
    from isaacgym_envs.tasks import franka_cabinet, franka_cube_stack

    v3 = z(n, 3)
    cabinet, _ = franka_cabinet.franka_cabinet_reward(v3, v3, v3, v3, v3, v3, v3, v3, z(n), z(n, 9),
                                                      franka_cabinet.FrankaCabinetEnvConfig())
    stack, _ = franka_cube_stack.franka_cube_stack_reward(v3, v3, v3, v3, v3,
                                                          franka_cube_stack.FrankaCubeStackEnvConfig())
    rough = anymal_terrain.anymal_terrain_reward(_zero_quantities(n), z(n, dtype=torch.bool),
                                                 dict.fromkeys([*anymal_terrain.REWARD_TERMS, "termination"], 1.0))
    return {
        "Anymal": list(legged),
        "AnymalTerrain": list(rough),
        "Go1": list(rough),  # AnymalTerrain's terms (tasks/go1.py)
        "G1": [*anymal_terrain.REWARD_TERMS, *g1.HUMANOID_TERMS, "clip", "termination"],  # G1.reward
        "FrankaCabinet": list(cabinet),
        "FrankaCubeStack": list(stack),
        "Cartpole": list(cart),
        "Ant": list(ant_terms),
        "Humanoid": [*humanoid.REWARD_COMPONENTS, "fall"],  # Humanoid.compute_reward adds `fall` (-10 on a fall)
        "ShadowHand": list(hand),
    }


def _zero_quantities(n: int) -> dict:
    """AnymalTerrain's reward quantities, all zero, for n worlds (12 joints, 4 feet and thighs)."""
    import torch

    shapes = {"lin_vel_b": (n, 3), "ang_vel_b": (n, 3), "commands": (n, 3), "projected_gravity_b": (n, 3),
              "torques": (n, 12), "dof_vel": (n, 12), "last_dof_vel": (n, 12), "base_height": (n,),
              "swing_time": (n, 4), "thigh_force_norm": (n, 4), "foot_force_w": (n, 4, 3), "actions": (n, 12),
              "last_actions": (n, 12), "hip_pos": (n, 4), "default_hip_pos": (4,)}
    return {**{name: torch.zeros(shape) for name, shape in shapes.items()},
            "first_contact": torch.zeros(n, 4, dtype=torch.bool)}


def top_level_keys() -> list[tuple[str, str, str]]:
    """(key, default, comment) of each top-level key of cfg/config.yaml (defaults list and hydra left out)."""
    rows = []
    for line in (ROOT / "cfg" / "config.yaml").read_text().splitlines():
        found = re.match(r"^(\w+):\s*(.*?)\s*(?:#\s*(.*))?$", line)
        if found and found.group(1) not in ("defaults", "hydra"):
            rows.append((found.group(1), found.group(2), found.group(3) or ""))
    return rows


def schema_fields(what: str) -> list[tuple[str, str]]:
    """(key, default) of the shared schema of `task.sim` or `task.env` (isaacgym_envs/config/task.py, config/sim.py)."""
    import dataclasses

    from isaacgym_envs.config import EnvConfig, SimConfig

    schema = {"task.sim": SimConfig, "task.env": EnvConfig}[what]
    rows = []
    for f in dataclasses.fields(schema):
        default = f.default_factory() if f.default is dataclasses.MISSING else f.default  # lists: their factory
        text = "null" if default is None else f"{default:.6g}" if isinstance(default, float) else str(default)
        rows.append((f.name, text.lower() if isinstance(default, bool) else text))
    return rows


def table_rows(body: str) -> list[list[str]]:
    """Cells of a Markdown table's rows, header and rule left out (`\\|` stays inside a cell)."""
    rows = [line for line in body.strip().splitlines() if line.startswith("|")]
    return [[cell.strip() for cell in re.split(r"(?<!\\)\|", row)[1:-1]] for row in rows[2:]]


def render_section(what: str, meanings: dict[str, str]) -> str:
    """The Markdown table of one generated section."""
    kind, _, name = what.partition(" ")
    if kind == "observations":
        lines = ["| columns | term | size | meaning |", "|---|---|---:|---|"]
        start = 0
        for term, size in observation_layouts()[name]:
            columns = f"{start}" if size == 1 else f"{start}-{start + size - 1}"
            lines.append(f"| {columns} | `{term}` | {size} | {meanings.get(term, '')} |")
            start += size
    elif kind == "rewards":
        lines = ["| term | meaning |", "|---|---|"]
        lines += [f"| `{term}` | {meanings.get(term, '')} |" for term in reward_terms()[name]]
    elif what == "observation types":
        from isaacgym_envs.tasks.shadow_hand import OBSERVATION_TYPES

        sizes = dict(observation_layouts()["ShadowHand"])
        lines = ["| observationType | size | terms, in order |", "|---|---:|---|"]
        for obs_type, terms in OBSERVATION_TYPES.items():
            listed = ", ".join(f"`{t}`" for t in terms)
            lines.append(f"| `{obs_type}` | {sum(sizes[t] for t in terms)} | {listed} |")
    elif what == "top-level keys":
        lines = ["| key | default | meaning |", "|---|---|---|"]
        for key, default, comment in top_level_keys():
            lines.append(f"| `{key}` | `{default}` | {meanings.get(key) or comment} |")
    elif kind == "fields":
        lines = ["| key | default | meaning |", "|---|---|---|"]
        lines += [f"| `{key}` | `{default}` | {meanings.get(key, '')} |" for key, default in schema_fields(name)]
    else:
        raise ValueError(f"unknown generated section {what!r}")
    return "\n".join(lines) + "\n"


def existing_meanings(what: str, body: str) -> dict[str, str]:
    if what == "observation types":
        return {}
    name_column = 1 if what.startswith("observations") else 0
    return {row[name_column].strip("`"): row[-1] for row in table_rows(body) if len(row) > name_column}


def regenerated(text: str) -> str:
    def section(match: re.Match) -> str:
        what = match["what"]
        table = render_section(what, existing_meanings(what, match["body"]))
        return f"<!-- generated: {what} -->\n{table}<!-- end generated -->"

    return GENERATED.sub(section, text)


def test_generated_tables_match_the_code():
    tasks = [m["what"] for m in GENERATED.finditer(GENERATED_PAGES[0].read_text())]
    for task in ("Cartpole", "Ant", "Humanoid", "ShadowHand", "Anymal", "AnymalTerrain", "Go1", "G1"):
        assert f"observations {task}" in tasks and f"rewards {task}" in tasks, task
    for page in GENERATED_PAGES:
        text = page.read_text()
        assert GENERATED.search(text), f"{page.name} has no generated table"
        assert regenerated(text) == text, (f"{page.relative_to(ROOT)}'s tables differ from the code: run "
                                           "`python tests/test_docs.py --write` and fill in any empty meaning")
        for match in GENERATED.finditer(text):
            empty = [row[-3 if match["what"].startswith("observations") else 0] for row in table_rows(match["body"])
                     if not row[-1]]
            assert match["what"] == "observation types" or not empty, (
                f"{page.relative_to(ROOT)}, table '{match['what']}': write the meaning of {', '.join(empty)}")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--run"] and len(sys.argv) == 4:
        runner_main(sys.argv[2], sys.argv[3])
    elif sys.argv[1:] == ["--write"]:
        sys.path.insert(0, str(ROOT))
        for page in GENERATED_PAGES:
            page.write_text(regenerated(page.read_text()))
            print(f"wrote {page.relative_to(ROOT)}")
    else:
        print("usage: python tests/test_docs.py --write | --run SPEC RESULTS", file=sys.stderr)
        sys.exit(2)
