"""The one exception type for user mistakes: train.py prints its message as a single line and exits 2."""

from __future__ import annotations

from collections.abc import Iterable


class ConfigError(ValueError):
    """A bad value in the user's config or command line; the message names the value and what is allowed."""


def did_you_mean(name: str, options: Iterable[str]) -> str:
    """` Did you mean 'X'?` for the option closest to `name`, case first (`humanoid` -> `Humanoid`); '' if none."""
    import difflib

    options = list(options)
    by_case = {option.lower(): option for option in options}
    if name.lower() in by_case:
        return f" Did you mean '{by_case[name.lower()]}'?"
    close = difflib.get_close_matches(name.lower(), list(by_case), n=1)
    return f" Did you mean '{by_case[close[0]]}'?" if close else ""
