# Population-based training off (the default). docs/pbt.md; schema: isaacgym_envs/config/pbt.py PbtConfig.
enabled: false
