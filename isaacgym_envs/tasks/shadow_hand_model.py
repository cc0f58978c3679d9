"""The ShadowHand task's model: gymnasium-robotics' Shadow Hand edited for MuJoCo Warp, and its worst-case buffers.

The OpenAI Shadow Hand of the `gymnasium-robotics` package (MIT), `envs/assets/hand/manipulate_block.xml`,
read from the installed package (its files are located with `importlib.util.find_spec`, so the package itself,
which imports PettingZoo, is never imported) and edited at load time through `mujoco.MjSpec`:

- `target`, the goal marker, loses its free joint and becomes a mocap body: as shipped it is a second free body
  that falls under gravity (it does not collide), adding 7 qpos / 6 dofs of useless integration per world. Its pose
  lives in the task's torch buffers; the mocap pose is written only so a viewer shows it (displaced beside the
  hand, as IsaacGymEnvs shows its goal).
- `floor0` is removed: the hand is fixed 14 cm above it, so a dropped cube would come to rest within
  `fallDistance` (0.24 m) of the goal and its episode would never end. Without it a dropped cube falls past
  `fallDistance` in about 0.2 s and its env resets, as in IsaacGymEnvs.
- `robot0:V_thbase` and `robot0:V_thhub`, 1 mm placeholder boxes in the visual group, inherit contype=1
  conaffinity=1 from `robot0:asset_class` and so collide with every hand capsule and the cube; they are made
  visual-only (contype=conaffinity=0), as their `V_` name and group say they are meant to be.
- `meshCollision=False` (default): `robot0:C_forearm`, the only mesh collider (the finger and palm colliders are
  already capsules and boxes; the 23 other meshes are visual-only), becomes a box of the same pose and of the
  mesh's bounding box, and native CCD is disabled (`mjDSBL_NATIVECCD`): MuJoCo Warp 4.0 otherwise sends box-box
  pairs (cube vs palm) through its convex GJK/EPA pipeline too; disabled, they use its primitive box-box collider,
  as MuJoCo C always does. Every collision pair is then primitive and no convex kernel is compiled. Measured on
  the 2-core CPU device (Warp 1.19, MuJoCo Warp 4.0.0), 16 worlds, 8 substeps: cold kernel compile up to the
  first step 81 s as shipped, 71 s with the box forearm (box-box still convex), 68 s all-primitive; warm-cache
  CPU time of one control step's physics (8 substeps + forward, same buffers) 34.0 ms, 31.9 ms and 29.6 ms
  (docs/tasks.md#shadowhand has these measurements).
  In random rollouts (MuJoCo C, 10 episodes) the cube never touched the forearm: the box changes no in-hand contact.
- Sensors added for the five fingertips (sites `robot0:S_<f>tip`): framepos, framequat, framelinvel and
  frameangvel, world frame, so fingertip poses and velocities are read by name from `sensordata`.

Everything else (20 position actuators with their gains and force limits, 44 fixed tendons with the distal-joint
couplings, the finger-finger contact pairs (19 declared, one twice), joint damping/armature/frictionloss, the 5
fingertip touch sensors, the 5 cm 71 g cube, the Newton solver with 20 iterations) is used as shipped.

`shadow_hand_buffer_sizes` gives the model's worst-case contacts and constraint rows per world (100 and 512), the
default `task.sim.nconmax` / `njmax`, so no world can overflow however the hand moves.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mujoco
import numpy as np

from isaacgym_envs.sim import BufferSizes
from isaacgym_envs.utils.errors import ConfigError

FINGERTIPS = ("ff", "mf", "rf", "lf", "th")  # first, middle, ring, little finger, thumb


def shadow_hand_asset_dir() -> Path:
    """`envs/assets/hand` of the installed gymnasium-robotics package (located, not imported)."""
    spec = importlib.util.find_spec("gymnasium_robotics")
    if spec is None or not spec.submodule_search_locations:
        raise ConfigError("task ShadowHand needs the gymnasium-robotics package (its Shadow Hand model); "
                          "install it with `pip install gymnasium-robotics`")
    return Path(next(iter(spec.submodule_search_locations))) / "envs" / "assets" / "hand"


def shadow_hand_spec(mesh_collision: bool = False) -> mujoco.MjSpec:
    """The package's `manipulate_block.xml` with the edits listed in this module's docstring."""
    spec = mujoco.MjSpec.from_file(str(shadow_hand_asset_dir() / "manipulate_block.xml"))
    target = spec.body("target")
    for joint in list(target.joints):
        spec.delete(joint)
    target.mocap = True
    spec.delete(spec.geom("floor0"))
    for name in ("robot0:V_thbase", "robot0:V_thhub"):
        geom = spec.geom(name)
        geom.contype, geom.conaffinity = 0, 0
    if not mesh_collision:
        _replace_mesh_with_box(spec, "robot0:C_forearm")
        # MuJoCo Warp sends box-box pairs (cube vs palm) through its convex (GJK/EPA) pipeline unless native CCD
        # is disabled; disabled, they use the primitive box-box collider, as MuJoCo C always does.
        spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_NATIVECCD
    for sensor_type, suffix in ((mujoco.mjtSensor.mjSENS_FRAMEPOS, "pos"),
                                (mujoco.mjtSensor.mjSENS_FRAMEQUAT, "quat"),
                                (mujoco.mjtSensor.mjSENS_FRAMELINVEL, "linvel"),
                                (mujoco.mjtSensor.mjSENS_FRAMEANGVEL, "angvel")):
        for finger in FINGERTIPS:  # one contiguous sensordata block per quantity
            spec.add_sensor(name=f"task:{finger}tip_{suffix}", type=sensor_type, objtype=mujoco.mjtObj.mjOBJ_SITE,
                            objname=f"robot0:S_{finger}tip")
    return spec


def _replace_mesh_with_box(spec: mujoco.MjSpec, geom_name: str) -> None:
    """Turn a mesh geom into the box of its compiled pose and bounding box (MuJoCo re-centres meshes at compile)."""
    compiled = spec.compile()
    gid = compiled.geom(geom_name).id
    pos, quat, aabb = compiled.geom_pos[gid], compiled.geom_quat[gid], compiled.geom_aabb[gid]
    center = np.zeros(3)
    mujoco.mju_rotVecQuat(center, aabb[:3], quat)
    geom = spec.geom(geom_name)
    geom.type = mujoco.mjtGeom.mjGEOM_BOX
    geom.meshname = ""
    geom.size = aabb[3:]
    geom.pos = pos + center
    geom.quat = quat
    geom.alt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT


# Most contacts one call of MuJoCo Warp's primitive colliders writes for a geom pair (collision_primitive_core.py);
# any other pair (convex meshes through GJK/EPA) is bounded by MuJoCo's per-pair limit, mjMAXCONPAIR.
_MAX_PAIR_CONTACTS = {
    frozenset({mujoco.mjtGeom.mjGEOM_CAPSULE}): 2,
    frozenset({mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_BOX}): 2,
    frozenset({mujoco.mjtGeom.mjGEOM_BOX}): 8,
}
_EQUALITY_ROWS = {mujoco.mjtEq.mjEQ_CONNECT: 3, mujoco.mjtEq.mjEQ_WELD: 6, mujoco.mjtEq.mjEQ_JOINT: 1,
                  mujoco.mjtEq.mjEQ_TENDON: 1}


def shadow_hand_buffer_sizes(mj_model: mujoco.MjModel) -> BufferSizes:
    """Worst-case contacts (`nconmax`) and constraint rows (`njmax`) of one world, so neither buffer can overflow.

    Every geom pair that MuJoCo Warp keeps after its contype/conaffinity, weld and parent-child filtering (the
    explicit `<pair>`s included) is counted in contact at once, with its collider's most contacts; a contact takes
    2 (condim - 1) rows with the pyramidal cone (condim with the elliptic one, 1 for condim 1). One row is added per
    limited joint and tendon, per dof and tendon with frictionloss, and per equality row. `nconmax` also bounds the
    broadphase candidate list, which MuJoCo Warp keeps in the same pooled buffer. Primitive model: 100 contacts
    (38 candidate pairs), 512 rows.
    """
    from isaacgym_envs.sim.warp import mjw, wp  # here: importing the task (train.py's pre-flight) skips Warp

    with wp.ScopedDevice("cpu"):
        model = mjw.put_model(mj_model)
    pairs = model.nxn_geom_pair_filtered.numpy()
    pair_ids = model.nxn_pairid_filtered.numpy()[:, 0]
    elliptic = mj_model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    contacts, contact_rows = 0, 0
    for (geom1, geom2), pair_id in zip(pairs, pair_ids, strict=True):
        types = frozenset({mujoco.mjtGeom(mj_model.geom_type[geom1]), mujoco.mjtGeom(mj_model.geom_type[geom2])})
        most = _MAX_PAIR_CONTACTS.get(types, mujoco.mjMAXCONPAIR)
        condim = int(mj_model.pair_dim[pair_id]) if pair_id >= 0 else int(
            max(mj_model.geom_condim[geom1], mj_model.geom_condim[geom2]))
        rows = 1 if condim == 1 else (condim if elliptic else 2 * (condim - 1))
        contacts += most
        contact_rows += most * rows
    other_rows = int(mj_model.jnt_limited.sum() + mj_model.tendon_limited.sum()
                     + (mj_model.dof_frictionloss > 0).sum() + (mj_model.tendon_frictionloss > 0).sum())
    other_rows += sum(_EQUALITY_ROWS[mujoco.mjtEq(t)] for t in mj_model.eq_type)
    return BufferSizes(nconmax=max(contacts, len(pairs)), njmax=contact_rows + other_rows)
