"""Does MuJoCo Warp add a geom's contact margin twice on a heightfield (as 4.1.0 did)? `python
benchmarks/checks/hfield_margin.py`: a sphere (r 0.1 m) dropped on a flat heightfield, with a margin on one geom, the
other or both; its rest height above the ground on MuJoCo C and on MuJoCo Warp (Warp's CPU device), and Warp's
jitter over the last 100 steps. docs/terrain.md quotes the figures; isaacgym_envs/terrain/hfield.py zeroes the
margins."""

from __future__ import annotations

import mujoco
import mujoco_warp as mjw
import numpy as np
import warp as wp

XML = """<mujoco><option timestep="0.002"/>
<asset><hfield name="h" nrow="20" ncol="20" size="2 2 0.5 0.1"/></asset>
<worldbody><geom type="hfield" hfield="h" margin="{hfield}"/>
<body pos="0 0 0.5"><freejoint/><geom type="sphere" size="0.1" margin="{sphere}" mass="1"/></body></worldbody>
</mujoco>"""


def rest_heights(sphere: float, hfield: float, steps: int = 1500) -> tuple[float, float, float]:
    """(MuJoCo C rest height, MuJoCo Warp mean rest height, Warp's range over the last 100 steps), in m."""
    m = mujoco.MjModel.from_xml_string(XML.format(sphere=sphere, hfield=hfield))
    d = mujoco.MjData(m)
    for _ in range(steps):
        mujoco.mj_step(m, d)
    with wp.ScopedDevice("cpu"):
        mw = mjw.put_model(m)
        dw = mjw.put_data(m, mujoco.MjData(m), nworld=1, nconmax=64, njmax=128)
        heights = []
        for i in range(steps):
            mjw.step(mw, dw)
            if i >= steps - 100:
                heights.append(dw.qpos.numpy()[0, 2] - 0.1)
    return d.qpos[2] - 0.1, float(np.mean(heights)), float(np.ptp(heights))


if __name__ == "__main__":
    wp.config.quiet = True
    print(f"mujoco {mujoco.__version__}, warp {wp.__version__}")
    for sphere, hfield in ((0.0, 0.0), (0.01, 0.0), (0.0, 0.01), (0.01, 0.01)):
        c, w, jitter = rest_heights(sphere, hfield)
        print(f"margin sphere {sphere} m, heightfield {hfield} m: rest MuJoCo C {c * 1e3:.2f} mm, MuJoCo Warp "
              f"{w * 1e3:.2f} mm (jitter {jitter * 1e3:.2f} mm)")
