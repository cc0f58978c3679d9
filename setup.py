"""Install with `pip install -e .` (torch first: `pip install torch` for your CUDA, or torch==2.13.0 for CPU)."""

from setuptools import find_packages, setup

setup(
    name="isaacgym_envs",
    version="0.1.0",
    description="IsaacGymEnvs-style GPU-parallel robot learning on MuJoCo Warp with rl_games PPO",
    # hydra_plugins.*: the population launcher (docs/pbt.md); Hydra finds launchers only in that namespace package
    packages=find_packages(include=["isaacgym_envs", "isaacgym_envs.*"]) + ["hydra_plugins.isaacgym_envs_launcher"],
    python_requires=">=3.10",
    install_requires=[
        "hydra-core>=1.3.2,<1.4",
        "omegaconf>=2.3",
        "torch>=2.4",
        # Pinned to the minor versions the tests and benchmarks ran on (README "Versions"): MuJoCo 4 split its package
        # (mujoco-core, mujoco-studio) and a minor release changes contacts and solver results.
        "mujoco>=4.2,<4.3",
        "mujoco-warp>=4.2,<4.3",
        "warp-lang>=1.20,<1.21",
        "rl-games==1.6.5",
        "tensorboard",
        "wandb",
        "gymnasium",
        "gymnasium-robotics",  # the ShadowHand task's Shadow Hand model (MIT), read from the installed package
        "rich",  # the live training progress bar
        "matplotlib>=3.7",  # the end-of-run summary plot (summary.png)
        "imageio>=2.31",  # capture_video MP4s, with imageio-ffmpeg's bundled ffmpeg
        "imageio-ffmpeg",
        "onnx",  # python -m isaacgym_envs.export
        "onnxscript",  # torch.onnx's torch.export-based exporter
        "onnxruntime",  # the export checks the ONNX actor against the torch policy
    ],
    extras_require={
        "test": ["pytest>=8", "pytest-timeout", "pytest-xdist", "ruff"],
        # Other RL libraries (docs/rl-libraries.md; extra names without `_` or `-`: pip < 23.3 does not normalise
        # `.[rsl_rl]` to the metadata's `rsl-rl`): `train=<Task>RslRl`, `train=<Task>Skrl`
        "rslrl": ["rsl-rl-lib>=6.1,<7"],  # its VecEnv with TensorDict observations and MLPModel (6.x API)
        "skrl": ["skrl>=2.1,<3"],  # skrl 2's Isaac Lab wrapper and Runner
        "sweep": [  # README "Sweeps": scale-out and search for `train.py -m`
            "hydra-ray-launcher>=1.2.2",  # hydra/launcher=ray_per_gpu (brings ray[default]<3)
            "hydra-submitit-launcher>=1.2.0",  # hydra/launcher=slurm_per_gpu
            "hydra-optuna-sweeper>=1.3.0",  # hydra/sweeper=optuna_ppo (brings optuna 2.10: it pins optuna<3)
            "sqlalchemy<2",  # optuna 2.10's database storage (hydra.sweeper.storage=sqlite:///...) fails on 2.x
        ],
    },
)
