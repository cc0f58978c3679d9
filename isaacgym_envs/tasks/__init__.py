"""The shipped tasks, registered by name (`isaacgym_envs.registry`); each module is imported on first use.

Any other task names its class in its own YAML, `class: "pkg.module:Class"` (docs/writing-your-own-task.md), so a
task from outside the package needs no edit here.
"""

from __future__ import annotations

from isaacgym_envs.registry import register_task, task_class

__all__ = ["task_class"]

for _name, _entry_point in {
    "Ant": "isaacgym_envs.tasks.ant:Ant",
    "Anymal": "isaacgym_envs.tasks.anymal:Anymal",
    "AnymalTerrain": "isaacgym_envs.tasks.anymal_terrain:AnymalTerrain",
    "Cartpole": "isaacgym_envs.tasks.cartpole:Cartpole",
    "CartpoleCamera": "isaacgym_envs.tasks.cartpole_camera:CartpoleCamera",
    "FrankaCabinet": "isaacgym_envs.tasks.franka_cabinet:FrankaCabinet",
    "FrankaCubeStack": "isaacgym_envs.tasks.franka_cube_stack:FrankaCubeStack",
    "G1": "isaacgym_envs.tasks.g1:G1",
    "Go1": "isaacgym_envs.tasks.go1:Go1",
    "Humanoid": "isaacgym_envs.tasks.humanoid:Humanoid",
    "ShadowHand": "isaacgym_envs.tasks.shadow_hand:ShadowHand",
}.items():
    register_task(_name, _entry_point)
