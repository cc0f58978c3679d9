# Decentralized population-based training, IsaacGymEnvs' keys and values (its cfg/pbt/pbt_default.yaml); docs/pbt.md.
# One learner:      python train.py pbt=pbt_default pbt.num_policies=4 pbt.policy_idx=0 task=Ant
# Whole population: python train.py -m pbt=pbt_default pbt.num_policies=4 pbt.policy_idx=0,1,2,3 task=Ant
# Schema: isaacgym_envs/config/pbt.py PbtConfig (a misspelled key or an out-of-range value is a one-line error).
defaults:
  - mutation: default_mutation
  - override /hydra/launcher@_global_.hydra.launcher: population  # -m: every learner at once, each in its own process (docs/pbt.md)

enabled: true

policy_idx: 0  # this learner's index in the population, 0..num_policies-1 (unique per learner)
num_policies: 8  # learners in the population
# The shared folder the learners exchange checkpoints through. Relative: inside the run dir's parent (runs/ for a
# single run, the sweep dir for `-m`); absolute: as given (a shared filesystem for learners on several machines).
workspace: pbt_workspace

dbg_mode: false  # PBT steps even with one learner or no clear gap (debugging only; never in real experiments)

interval_steps: 10000000  # env steps (all envs) between PBT iterations: save, compare, maybe replace and mutate
start_after: 10000000  # env steps after each (re)start before this learner may be replaced again
initial_delay: 20000000  # env steps from the very start before any replacement (lets the population diversify)

replace_fraction_worst: 0.125  # the worst ceil(fraction x num_policies) learners may be replaced
replace_fraction_best: 0.3  # a replaced learner takes the weights of one of the best ceil(fraction x num_policies)

# Replace only when the better learner's objective exceeds this learner's by more than this fraction of the
# population's std (its worst 20% left out) and by more than this fraction of the better objective's magnitude.
replace_threshold_frac_std: 0.5
replace_threshold_frac_absolute: 0.05

mutation_rate: 0.15  # probability that each parameter of `mutation` is mutated
change_min: 1.1  # mutate_float multiplies or divides by U(change_min, change_max)
change_max: 1.5
