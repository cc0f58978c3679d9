# ShadowHand reports extras["true_objective"] (goals reached per episode), so its reward weights can be mutated:
# the objective does not move with them. Modelled on IsaacGymEnvs' allegro_hand_mutation.yaml.
task.env.distRewardScale: mutate_float
task.env.rotRewardScale: mutate_float
task.env.rotEps: mutate_float
task.env.reachGoalBonus: mutate_float

train.params.config.learning_rate: mutate_float
train.params.config.grad_norm: mutate_float
train.params.config.entropy_coef: mutate_float
train.params.config.critic_coef: mutate_float
train.params.config.bounds_loss_coef: mutate_float
train.params.config.kl_threshold: mutate_float

train.params.config.e_clip: mutate_eps_clip

train.params.config.mini_epochs: mutate_mini_epochs

train.params.config.gamma: mutate_discount
