"""Decentralized population-based training as IsaacGymEnvs 1.5 has it (its isaacgymenvs/pbt/, BSD-3, NVIDIA).

`mutation` holds the mutation functions; `workspace` the shared folder the learners exchange checkpoints
through; `learner` one learner's PBT step (save, compare, replace, mutate, restart); `summary` the population's
summary. docs/pbt.md documents it.
"""
