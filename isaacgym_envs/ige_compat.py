"""IsaacGymEnvs 1.5.1's own files, taken as they are: its resolvers, its task YAMLs' keys, its train YAMLs' extras.

- `register_resolvers()`: `eq`, `contains`, `if`, `resolve_default` (isaacgymenvs/__init__.py), so its YAMLs compose.
  They treat our `null` defaults (`num_envs: null`, `max_iterations: null`) as IsaacGymEnvs treats its `''`.
- `translate_task(values, ...)`: a task YAML in IsaacGymEnvs' layout (`physics_engine`, `sim.physx`, `env.asset`,
  `task.randomization_params`, ...) -> our schema's layout, with one note for each key that means nothing here, and
  a one-line error for a value whose meaning would be lost (`useRelativeControl: True`, `sim.gravity` other than the
  MJCF's, ...). A YAML in our layout passes unchanged, but for an `env.terrain` block (IsaacGymEnvs' place for
  AnymalTerrain's terrain keys), which moves to `terrain` in either layout (`translate_terrain`). What one task's
  YAML holds beyond the shared keys, its config class declares (`TaskConfig.isaacgymenvs`, an
  `IsaacGymEnvsTranslation`): nothing here branches on a task's name.
- `train_notes(train, checkpoint)`: `train.params.load_checkpoint` / `load_path`, which rl_games 1.6 never reads
  (IsaacGymEnvs derives both from `checkpoint`): popped, and a note when they name something `checkpoint` does not.
- `make_notes(...)`: the `make()` arguments of IsaacGymEnvs' signature that do nothing here.

docs/coming-from-isaacgymenvs.md is the user's table of all of this.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

from omegaconf import OmegaConf

from isaacgym_envs.utils.errors import ConfigError

DOC = "docs/coming-from-isaacgymenvs.md"


def _text(value: Any) -> str:
    return "" if value is None else str(value)


def _unset(value: Any) -> bool:
    return value is None or value == ""


RESOLVERS = {
    "eq": lambda x, y: _text(x).lower() == _text(y).lower(),
    "contains": lambda x, y: _text(x).lower() in _text(y).lower(),
    "if": lambda pred, a, b: a if pred else b,
    "resolve_default": lambda default, arg: default if _unset(arg) else arg,
}


def register_resolvers() -> None:
    """Register IsaacGymEnvs' OmegaConf resolvers (idempotent; an existing one of the same name is kept)."""
    for name, resolver in RESOLVERS.items():
        if not OmegaConf.has_resolver(name):
            OmegaConf.register_new_resolver(name, resolver)


register_resolvers()

# -- train YAMLs ------------------------------------------------------------------------------------------------------
TRAIN_PARAMS_KEYS = frozenset({"load_checkpoint", "load_path"})  # IsaacGymEnvs' `${if:${...checkpoint},True,False}`


PLAYER_KEYS = {  # rl_games' `config.player` keys -> what test=True does instead (playback.py)
    "games_num": "playback runs test_steps control steps in every env",
    "render": "headless=False opens the viewer, capture_video=True records",
    "print_stats": "playback prints one summary line",
}


def train_notes(train: dict, checkpoint: str, source: str, test: bool = False) -> list[str]:
    """Pop IsaacGymEnvs' `params.load_checkpoint` / `params.load_path` from `train` (a plain dict about to go to
    rl_games). As there, they only mirror `checkpoint=` (rl_games 1.6's Runner reads neither): a value that names
    another file is noted as ignored, so a user who set one by hand learns to pass `checkpoint=` instead. With
    `test`, also a note for each `config.player` key that our bounded playback does not read."""
    params = train.get("params") or {}
    player = (params.get("config") or {}).get("player") or {}
    notes = []
    if test:
        for key, why in PLAYER_KEYS.items():
            if key in player:
                notes.append(f"note: train.params.config.player.{key}={player[key]} ({source}) is ignored here: {why}")
        if player.get("deterministic", True) is False:
            notes.append(f"note: train.params.config.player.deterministic=False ({source}) is ignored here: playback "
                         f"uses the policy's mean action")
    load = params.pop("load_checkpoint", None)
    path = params.pop("load_path", None)
    if path not in (None, "") and str(path) != checkpoint:
        notes.append(f"note: train.params.load_path={path} ({source}) is ignored, as in IsaacGymEnvs (rl_games 1.6 "
                     f"never reads it): the checkpoint loaded is checkpoint={checkpoint!r}; pass checkpoint=PATH")
    elif load and not checkpoint:
        notes.append(f"note: train.params.load_checkpoint={load} ({source}) is ignored, as in IsaacGymEnvs: no "
                     f"checkpoint=PATH was given, so training starts fresh")
    return notes


# -- task YAMLs -------------------------------------------------------------------------------------------------------
PHYSX = "PhysX only; MuJoCo Warp's solver settings live in the task's MJCF <option>"
# env keys of IsaacGymEnvs' task YAMLs with nothing to do here -> why (one note each when present).
IGNORED_ENV_KEYS = {
    "envSpacing": "each world is its own MuJoCo Warp world, so there is nothing to space apart",
    "enableDebugVis": "there is no debug drawing (headless=False opens the viewer)",
    "enableCameraSensors": "cameras are task.env.cameras (docs/cameras.md)",
    "aggregateMode": "PhysX actor aggregates; all worlds are one MuJoCo Warp batch",
    "plane": "the ground is the MJCF's floor geom (its friction is set there; randomize it with "
             "task.randomization.physics.friction)",
    "asset": "the model is the task's own MJCF under assets/ (a task is one file with one model)",
    "dofSpeedScale": "it scales relative control only (useRelativeControl), which is not supported",
    "startPositionNoise": "the hand's start pose is fixed; resetPositionNoise is the object's start noise",
    "forceProbRange": "random object forces are off (forceScale 0); pushes are task.randomization.push",
    "forceDecay": "random object forces are off (forceScale 0); pushes are task.randomization.push",
    "forceDecayInterval": "random object forces are off (forceScale 0); pushes are task.randomization.push",
}
# env keys whose value here is fixed: the file may carry that value (noted), any other is an error.
FIXED_ENV_KEYS = {
    "powerScale": (1.0, "actions scale the MJCF actuators' gear as they are"),
    "stiffnessScale": (1.0, "the servos' stiffness is the MJCF actuators' kp"),
    "forceLimitScale": (1.0, "the servos' force limits are the MJCF actuators' forcerange"),
    "useRelativeControl": (False, "actions are absolute joint position targets"),
    "objectType": ("block", "the object is the cube of assets/"),
    "startRotationNoise": (0.0, "the object starts upright"),
    "resetRotationNoise": (0.0, "the object's start orientation is not randomized"),
    "forceScale": (0.0, "there are no random object forces (task.randomization.push pushes bodies)"),
}
IGNORED_SIM_KEYS = {
    "up_axis": "z is up in every MJCF here",
    "use_gpu_pipeline": "the whole step runs on sim_device",
    "physx": PHYSX,
}
GRAVITY = [0.0, 0.0, -9.81]

# randomization_params -> RandomizationConfig: (IsaacGymEnvs section, property) -> our named physics parameter.
PHYSICS_PROPERTIES = {
    ("rigid_body_properties", "mass"): "mass",
    ("rigid_shape_properties", "friction"): "friction",
    ("dof_properties", "damping"): "damping",
}


@dataclass(frozen=True)
class IsaacGymEnvsTranslation:
    """What one task's IsaacGymEnvs YAML holds beyond the keys every task shares, declared by the task's config class
    (`TaskConfig.isaacgymenvs`) so that `translate_task` never branches on a task's name."""

    dropped_env_keys: tuple[str, ...] = ()  # env keys of IsaacGymEnvs' version that mean nothing here: one note
    dropped_why: str = ""  # that note's reason
    stiffness_is_servo_gain: bool = False  # dof_properties.stiffness is a PD servo's kp here -> actuator_gain


def is_isaacgymenvs_task(values: dict) -> bool:
    """Whether a task YAML is in IsaacGymEnvs' layout (rather than ours)."""
    sim = values.get("sim") if isinstance(values.get("sim"), dict) else {}
    env = values.get("env") if isinstance(values.get("env"), dict) else {}
    return ("physics_engine" in values or isinstance(values.get("task"), dict) or "physx" in sim
            or "asset" in env or "randomization_params" in values)


def translate_task(values: dict, source: str, env_keys: set[str], physics_defaults: set[str],
                   task: IsaacGymEnvsTranslation) -> tuple[dict, list[str]]:
    """IsaacGymEnvs' task layout -> ours (a new dict) and the notes to print. `env_keys` are the task schema's env
    fields (a key in both layouts keeps its value), `physics_defaults` the physics parameters our randomization
    switches on by default (switched off unless the file lists them), `task` what the task's own keys become.
    A dict in our layout is returned as it is."""
    if not is_isaacgymenvs_task(values):
        if "terrain" in (values.get("env") or {}) and "terrain" not in env_keys:  # its terrain block, where it puts it
            values = copy.deepcopy(values)
            notes = []
            _move_terrain_block(values, source, notes)
            return values, notes
        return values, []
    values = copy.deepcopy(values)
    notes: list[str] = []
    if "terrain" in (values.get("env") or {}) and "terrain" not in env_keys:
        _move_terrain_block(values, source, notes)

    def note(key: str, why: str, value: Any = None) -> None:
        shown = f"{key}={value}" if value is not None and not isinstance(value, dict) else key
        notes.append(f"note: task.{shown} ({source}) is ignored here: {why}")

    if "physics_engine" in values:
        note("physics_engine", "the simulator is MuJoCo Warp", values.pop("physics_engine"))
    env = values.get("env") or {}
    for key in list(env):
        if key in env_keys:
            continue
        if key in IGNORED_ENV_KEYS:
            note(f"env.{key}", IGNORED_ENV_KEYS[key], env.pop(key))
        elif key in FIXED_ENV_KEYS:
            fixed, why = FIXED_ENV_KEYS[key]
            value = env.pop(key)
            if value != fixed and not (isinstance(fixed, str) and str(value).lower() == fixed):
                raise ConfigError(f"task.env.{key}={value} ({source}) is not supported here: only {fixed} ({why}); "
                                  f"see {DOC}")
            note(f"env.{key}", why, value)
    given = [key for key in task.dropped_env_keys if key in env and key not in env_keys]
    for key in given:
        env.pop(key)
    if given:
        notes.append(f"note: task.env.{{{','.join(given)}}} ({source}) are ignored here: {task.dropped_why} "
                     f"(see {DOC})")
    sim = values.get("sim") or {}
    for key, why in IGNORED_SIM_KEYS.items():
        if key in sim:
            note(f"sim.{key}", why, sim.pop(key))
    if "gravity" in sim:
        gravity = [float(g) for g in sim.pop("gravity")]
        if gravity != GRAVITY:
            raise ConfigError(f"task.sim.gravity={gravity} ({source}) is not supported here: gravity is the MJCF's "
                              f"<option gravity> ({GRAVITY}); randomize it with task.randomization.physics.gravity")
        note("sim.gravity", "gravity is the MJCF's <option gravity>, the same 0 0 -9.81", gravity)
    inner = values.pop("task", None) or {}
    if "randomize" in inner:
        values["randomize"] = inner["randomize"]
    params = inner.get("randomization_params", values.pop("randomization_params", None))
    if params is not None:
        values["randomization"] = translate_randomization(params, source, notes, physics_defaults,
                                                          task.stiffness_is_servo_gain)
    return values, notes


# -- the terrain block (AnymalTerrain.yaml's task.env.terrain) -> task.terrain ---------------------------------------
TERRAIN_TYPES = {"plane": "flat", "trimesh": "mixed"}  # terrainType -> task.terrain.type
TERRAIN_NOTES = {
    "slopeTreshold": "IsaacGymEnvs' triangle mesh turns steeper slopes into vertical faces; MuJoCo's heightfield "
                     "keeps each cell's two triangles (a step rises over one horizontalScale cell)",
}


def translate_terrain(block: dict, source: str, notes: list[str]) -> dict:
    """IsaacGymEnvs' `env.terrain` block -> our `task.terrain` (docs/terrain.md): `terrainType` becomes `type`
    (plane: flat, trimesh: mixed), the keys of the mixed map keep their names, and what MuJoCo has no equivalent
    for is noted, or one line when its value would be lost (a dynamicFriction other than staticFriction, a
    restitution other than 0)."""
    block = dict(block)
    where = "task.env.terrain"
    if "terrainType" in block:
        kind = str(block.pop("terrainType"))
        if kind not in TERRAIN_TYPES:
            raise ConfigError(f"{where}.terrainType={kind!r} ({source}) is not supported here; allowed: "
                              f"{', '.join(TERRAIN_TYPES)} (a task needs a ground)")
        block["type"] = TERRAIN_TYPES[kind]
    static = block.get("staticFriction")
    if "dynamicFriction" in block:
        dynamic = block.pop("dynamicFriction")
        if static is not None and float(dynamic) != float(static):
            raise ConfigError(f"{where}.dynamicFriction={dynamic} ({source}) is not supported here: MuJoCo has one "
                              f"sliding friction coefficient, staticFriction={static}; set both to one value")
        notes.append(f"note: {where}.dynamicFriction={dynamic} ({source}) is ignored here: MuJoCo's one sliding "
                     f"friction is staticFriction")
    if "restitution" in block:
        restitution = block.pop("restitution")
        if float(restitution) != 0.0:
            raise ConfigError(f"{where}.restitution={restitution} ({source}) is not supported here: only 0 (MuJoCo's "
                              f"contacts do not bounce); randomize task.randomization.physics.restitution instead")
        notes.append(f"note: {where}.restitution=0 ({source}) is ignored here: MuJoCo's contacts do not bounce")
    for key, why in TERRAIN_NOTES.items():
        if key in block:
            notes.append(f"note: {where}.{key}={block.pop(key)} ({source}) is ignored here: {why}")
    return block


def _move_terrain_block(values: dict, source: str, notes: list[str]) -> None:
    """`env.terrain` (IsaacGymEnvs' place) -> `terrain` (ours), translated; keys already under `terrain` yield."""
    block = translate_terrain(values["env"].pop("terrain") or {}, source, notes)
    values["terrain"] = {**block, **(values.get("terrain") or {})}


def _range(spec: dict, where: str, source: str) -> tuple[list[float], str]:
    """IsaacGymEnvs' (range, distribution) -> our [low, high] and distribution. Its gaussian range is [mean, std];
    ours is [low, high] with mean (low + high) / 2 and std (high - low) / 4 (clipped there): mean -+ 2 std."""
    low, high = (float(v) for v in spec["range"])
    distribution = spec.get("distribution", "gaussian")
    if distribution == "gaussian":
        return [low - 2 * high, low + 2 * high], "gaussian"
    if distribution in ("uniform", "loguniform"):
        return [low, high], distribution
    raise ConfigError(f"{where}.distribution={distribution!r} ({source}) is not allowed; allowed: uniform, "
                      f"loguniform, gaussian")


def _noise_std(spec: dict, where: str, source: str, notes: list[str]) -> float:
    """observations / actions: additive gaussian white noise [mean, std] -> our std."""
    if spec.get("operation", "additive") != "additive" or spec.get("distribution", "gaussian") != "gaussian":
        raise ConfigError(f"{where} ({source}): only additive gaussian noise is supported here (task.randomization."
                          f"observation_noise / action_noise_std)")
    mean, std = (float(v) for v in spec["range"])
    if mean != 0.0:
        raise ConfigError(f"{where}.range={list(spec['range'])} ({source}) is not supported here: the noise has mean "
                          f"0; only [0, std] ranges are")
    for key in ("range_correlated", "schedule", "schedule_steps"):
        if key in spec:
            notes.append(f"note: {where}.{key} ({source}) is ignored here: the noise is white and applies from the "
                         f"first step")
    return std


def _physics_param(spec: dict, where: str, source: str, notes: list[str], interval: int = 0) -> dict:
    (low, high), distribution = _range(spec, where, source)
    param = {"enabled": True, "range": [low, high], "distribution": distribution,
             "operation": spec.get("operation", "additive"), "resample_interval": interval}
    schedule = spec.get("schedule")
    if schedule == "linear":
        param["schedule_steps"] = int(spec.get("schedule_steps", 0))
    elif schedule is not None:
        notes.append(f"note: {where}.schedule={schedule} ({source}) is ignored here: only 'linear' has an equivalent "
                     f"(schedule_steps); this range applies from the first step")
    if spec.get("setup_only"):
        notes.append(f"note: {where}.setup_only ({source}) is ignored here: the value is drawn again on each world's "
                     f"reset")
    if "num_buckets" in spec:
        notes.append(f"note: {where}.num_buckets ({source}) is ignored here: PhysX material buckets; MuJoCo Warp "
                     f"draws each world's friction on its own")
    return param


def translate_randomization(params: dict, source: str, notes: list[str], physics_defaults: set[str],
                            stiffness_is_servo_gain: bool = False) -> dict:
    """IsaacGymEnvs' `randomization_params` -> our `randomization`: exactly what it lists, nothing of our defaults
    (physics entries, pushes, latency and noise not listed are switched off). `stiffness_is_servo_gain`: the task's
    dof stiffness is a PD servo's kp, randomized as actuator_gain."""
    root = "task.task.randomization_params"
    out: dict[str, Any] = {
        "physics": {name: {"enabled": False} for name in sorted(physics_defaults)},
        "push": {"enabled": False},
        "observation_noise": {"std": 0.0},
        "action_noise_std": 0.0,
        "action_latency": 0,
    }
    frequency = int(params.get("frequency", 1))
    for key in params:
        where = f"{root}.{key}"
        spec = params[key]
        if key == "frequency":
            notes.append(f"note: {where}={spec} ({source}): physics parameters are drawn on each world's reset "
                         f"here; sim_params (gravity) are drawn every {spec} control steps")
        elif key == "observations":
            out["observation_noise"]["std"] = _noise_std(spec, where, source, notes)
        elif key == "actions":
            out["action_noise_std"] = _noise_std(spec, where, source, notes)
        elif key == "sim_params":
            for name, sub in spec.items():
                if name != "gravity":
                    notes.append(f"note: {where}.{name} ({source}) is ignored here: only gravity has an equivalent")
                    continue
                out["physics"]["gravity"] = _physics_param(sub, f"{where}.gravity", source, notes, frequency)
        elif key == "actor_params":
            _translate_actors(spec, stiffness_is_servo_gain, f"{where}", source, notes, out["physics"])
        else:
            notes.append(f"note: {where} ({source}) is ignored here: no equivalent in task.randomization")
    return out


def _translate_actors(actors: dict, stiffness_is_servo_gain: bool, root: str, source: str, notes: list[str],
                      physics: dict) -> None:
    """actor_params.<actor>.<section>.<property> -> physics.<name>. Ours applies one range to every body / geom /
    dof of the model, so the first actor that lists a property sets it; another actor's different range is noted."""
    taken: dict[str, str] = {}
    for actor, sections in actors.items():
        for section, props in sections.items():
            where = f"{root}.{actor}.{section}"
            if not isinstance(props, dict):
                notes.append(f"note: {where} ({source}) is ignored here: {section} has no equivalent "
                             f"(MuJoCo draws the MJCF's colours)" if section == "color"
                             else f"note: {where} ({source}) is ignored here: no equivalent")
                continue
            if section == "scale":
                notes.append(f"note: {where} ({source}) is ignored here: body scale cannot vary per world in one "
                             f"MuJoCo Warp model")
                continue
            for prop, spec in props.items():
                name = PHYSICS_PROPERTIES.get((section, prop))
                if section == "dof_properties" and prop == "stiffness":
                    if stiffness_is_servo_gain:
                        name = "actuator_gain"
                    else:
                        notes.append(f"note: {where}.{prop} ({source}) is ignored here: the joints are torque-driven "
                                     f"(IsaacGymEnvs' dof stiffness is 0 there too)")
                        continue
                if name is None:
                    notes.append(f"note: {where}.{prop} ({source}) is ignored here: no per-world equivalent "
                                 f"(task.randomization.physics names friction, mass, com, damping, armature, "
                                 f"actuator_gain, gravity)")
                    continue
                param = _physics_param(spec, f"{where}.{prop}", source, notes)
                if name in taken:
                    if param != physics[name]:
                        notes.append(f"note: {where}.{prop} ({source}) is ignored here: one {name} range applies to "
                                     f"the whole model, the one of {taken[name]}")
                    continue
                physics[name] = param
                taken[name] = f"{where}.{prop}"


# -- make() -----------------------------------------------------------------------------------------------------------
MAKE_DEFAULTS = {"graphics_device_id": -1, "multi_gpu": False, "virtual_screen_capture": False, "force_render": True}
MAKE_IGNORED = {
    "graphics_device_id": "make() opens no viewer; train.py's viewer and videos render with MuJoCo on the host",
    "multi_gpu": "make() builds one task on sim_device; multi-GPU training is train.py multi_gpu=True under torchrun",
    "virtual_screen_capture": "make() opens no viewer; record videos with train.py capture_video=True",
    "force_render": "make() opens no viewer, so nothing renders",
}


def make_notes(**given: Any) -> list[str]:
    """One note for each of IsaacGymEnvs' make() arguments given a value other than its default."""
    return [f"note: make({key}={value!r}) is ignored here: {MAKE_IGNORED[key]}"
            for key, value in given.items() if value != MAKE_DEFAULTS[key]]
