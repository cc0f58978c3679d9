"""Model objects by name: the id, or one error line that lists the names the model does have."""

from __future__ import annotations

import mujoco

from isaacgym_envs.utils.errors import ConfigError

# kind -> (MuJoCo object type, the model's count field, plural for the message)
_KINDS = {
    "body": (mujoco.mjtObj.mjOBJ_BODY, "nbody", "bodies"),
    "joint": (mujoco.mjtObj.mjOBJ_JOINT, "njnt", "joints"),
    "geom": (mujoco.mjtObj.mjOBJ_GEOM, "ngeom", "geoms"),
    "camera": (mujoco.mjtObj.mjOBJ_CAMERA, "ncam", "cameras"),
    "texture": (mujoco.mjtObj.mjOBJ_TEXTURE, "ntex", "textures"),
}


def model_name(mj_model: mujoco.MjModel) -> str:
    """The MJCF's `<mujoco model=...>` name (the first entry of `names`), for messages."""
    return bytes(mj_model.names[:mj_model.names.index(b"\0")]).decode() or "unnamed"


def model_names(mj_model: mujoco.MjModel, kind: str) -> list[str]:
    """The named objects of `kind` ("body", "joint", "geom", "camera", "texture"), in id order."""
    obj, count, _ = _KINDS[kind]
    names = (mujoco.mj_id2name(mj_model, obj, i) for i in range(getattr(mj_model, count)))
    return [name for name in names if name]


def object_id(mj_model: mujoco.MjModel, kind: str, name: str, where: str, model: str,
              error: type[Exception] = ConfigError) -> int:
    """The id of the `kind` called `name`; otherwise `error`, one line: `where` (the setting that named it), the
    `model` it was looked up in, and the names there are."""
    obj, _, plural = _KINDS[kind]
    found = mujoco.mj_name2id(mj_model, obj, name)
    if found < 0:
        listed = ", ".join(model_names(mj_model, kind)) or "none with a name (give one a name=... in the MJCF)"
        raise error(f"{where}: the {model} model has no {kind} named {name!r}; its {plural}: {listed}")
    return found
