# MuJoCo's viewer window on env 0 when headless=False and a display is there (the default). docs/viewer.md;
# schema: isaacgym_envs/config/viewer.py ViewerConfig. viewer=web streams a batch of worlds to a browser instead.
kind: gl
