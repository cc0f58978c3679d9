# Population-based training off (the default). docs/pbt.md; schema: isaacgym_envs/config.py PbtConfig.
enabled: false
