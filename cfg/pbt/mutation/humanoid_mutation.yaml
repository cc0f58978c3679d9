# IsaacGymEnvs' humanoid_mutation.yaml, less its reward weights: Humanoid reports no true_objective, so the
# objective is the mean episode reward and mutating its weights would let a learner inflate it. (IsaacGymEnvs'
# file also lists AllegroKuka's keys, which a Humanoid config does not have.)
train.params.config.reward_shaper.scale_value: mutate_float
train.params.config.learning_rate: mutate_float
train.params.config.grad_norm: mutate_float
train.params.config.entropy_coef: mutate_float
train.params.config.critic_coef: mutate_float
train.params.config.bounds_loss_coef: mutate_float

train.params.config.e_clip: mutate_eps_clip

train.params.config.mini_epochs: mutate_mini_epochs

train.params.config.gamma: mutate_discount
