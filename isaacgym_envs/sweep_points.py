"""The jobs of a `train.py -m` sweep, known before the first one starts, so that train.py validates each like a
single run (one line, exit 2, no sweep dir) instead of Hydra's many-line errors or a failed record per job.

The command line's comma lists and ranges are expanded with Hydra's own override parser and basic sweeper, in the
order that sweeper launches them. A sweeper that picks its points while it runs (Optuna: `hydra/sweeper=optuna_ppo`)
gets its base overrides, those that are not sweeps, checked.
"""

from __future__ import annotations

from collections.abc import Sequence

from isaacgym_envs.utils.errors import ConfigError


def sweep_points(overrides: Sequence[str]) -> list[list[str]]:
    """The override list of each job of a multirun over `overrides`, in launch order; for a sweeper other than the
    basic one a single list, the overrides that are not sweeps. A `glob(...)` sweep is left out (its options are
    the config groups', which Hydra finds). A command line Hydra cannot parse is one ConfigError line."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.core.override_parser.types import ValueType
    from hydra.errors import HydraException

    try:
        parsed = OverridesParser.create().parse_overrides(list(overrides))
    except HydraException as error:
        raise ConfigError(str(error).strip().splitlines()[0]) from None
    sweeper = next((str(o.value()) for o in parsed if o.key_or_group == "hydra/sweeper"), "basic")
    if sweeper != "basic":
        return [[o.input_line for o in parsed if not o.is_sweep_override()]]
    parsed = [o for o in parsed if o.value_type != ValueType.GLOB_CHOICE_SWEEP]  # its options: Hydra's to find
    try:
        return BasicSweeper.split_arguments(parsed, None)[0]
    except HydraException as error:  # interval(...): Optuna's, not the basic sweeper's
        raise ConfigError(str(error).strip().splitlines()[0]) from None
