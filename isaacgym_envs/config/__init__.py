"""Config schemas and start-up validation, one module per subsystem, free of torch and the simulator.

`sim` (task.sim), `cameras` (task.env.cameras), `randomization` (task.randomization, schemas only), `terrain`
(task.terrain), `task` (the schema every task's config extends, with task.env), `pbt`, `top_level` (the IsaacGymEnvs
top-level names), `values` (the shared value checks and the train config's value types) and `validation`
(`validate_config`: each part merged into its schema, one line for the first problem). Each task's schema lives
beside the task, in `isaacgym_envs/tasks/<task>.py`. This package imports no task and no RL library: it finds the
task class and each library's train-config check in `isaacgym_envs.registry`, which the tasks and
`isaacgym_envs.rl` fill (`isaacgym_envs.api` imports both). The names below are re-exported so that
`from isaacgym_envs.config import TaskConfig` works; modules inside the package import each other directly.

Each choice is one `Literal` with its tuple beside it (`PhysicsChoice` / `PHYSICS_ENGINES`, in utils/engines.py where
sim/ shares it); the schema fields stay `str`, as OmegaConf 2.3 takes no `Literal` field, and `__post_init__` checks
them against the tuple with a one-line error.
"""

from isaacgym_envs.config.cameras import (
    CAMERA_CHANNELS,
    IMAGE_DTYPES,
    MODALITIES,
    CameraConfig,
    ImageDtype,
    Modality,
    camera_tensor_bytes,
    check_cameras,
)
from isaacgym_envs.config.pbt import MUTATION_FUNCTIONS, PbtConfig
from isaacgym_envs.config.randomization import (
    DISTRIBUTIONS,
    OPERATIONS,
    CameraRandomizationConfig,
    Distribution,
    ObservationNoiseConfig,
    Operation,
    PushConfig,
    RandomizationConfig,
    RandomParamConfig,
    TerrainRandomizationConfig,
    TextureRandomizationConfig,
    VisualRandomizationConfig,
    default_physics,
)
from isaacgym_envs.config.sim import SimConfig, check_physics
from isaacgym_envs.config.task import EnvConfig, TaskConfig
from isaacgym_envs.config.terrain import TERRAIN_TYPES, TerrainConfig, TerrainType
from isaacgym_envs.config.top_level import (
    DEVICE_HELP,
    IGNORED_ISAACGYM_KEYS,
    VIDEO_RENDERERS,
    TopLevelConfig,
    VideoRenderer,
    pick_seed,
)
from isaacgym_envs.config.validation import (
    ValidatedConfig,
    check_train_config,
    map_seq_len,
    merge_into_schema,
    validate_config,
)
from isaacgym_envs.config.values import (
    NUMBER,
    annotation_type,
    check_value_types,
    require_positive,
    task_value_problem,
    type_problem,
)
from isaacgym_envs.ige_compat import IsaacGymEnvsTranslation
from isaacgym_envs.utils.engines import PHYSICS_ENGINES, PhysicsChoice

__all__ = [
    "CAMERA_CHANNELS", "DEVICE_HELP", "DISTRIBUTIONS", "IGNORED_ISAACGYM_KEYS", "IMAGE_DTYPES", "MODALITIES",
    "MUTATION_FUNCTIONS", "NUMBER", "OPERATIONS", "PHYSICS_ENGINES", "TERRAIN_TYPES", "VIDEO_RENDERERS", "CameraConfig",
    "CameraRandomizationConfig", "Distribution", "EnvConfig", "ImageDtype", "IsaacGymEnvsTranslation", "Modality",
    "ObservationNoiseConfig", "Operation", "PbtConfig", "PhysicsChoice", "PushConfig", "RandomParamConfig",
    "RandomizationConfig", "SimConfig", "TaskConfig", "TerrainConfig", "TerrainRandomizationConfig", "TerrainType",
    "TextureRandomizationConfig", "TopLevelConfig", "ValidatedConfig", "VideoRenderer", "VisualRandomizationConfig",
    "annotation_type", "camera_tensor_bytes", "check_cameras", "check_physics", "check_train_config",
    "check_value_types", "default_physics", "map_seq_len", "merge_into_schema", "pick_seed", "require_positive",
    "task_value_problem", "type_problem", "validate_config",
]
