# Which config values PBT mutates, and how (isaacgym_envs/pbt/mutation.py). IsaacGymEnvs' default_mutation.yaml.
# Keys are full config paths; a key this config lacks is left out (and named once at start-up).
train.params.config.reward_shaper.scale_value: mutate_float
train.params.config.learning_rate: mutate_float
train.params.config.grad_norm: mutate_float
train.params.config.entropy_coef: mutate_float
train.params.config.critic_coef: mutate_float
train.params.config.bounds_loss_coef: mutate_float

train.params.config.e_clip: mutate_eps_clip

train.params.config.mini_epochs: mutate_mini_epochs

train.params.config.gamma: mutate_discount
