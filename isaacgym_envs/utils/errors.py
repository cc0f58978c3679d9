"""The one exception type for user mistakes: train.py prints its message as a single line and exits 2."""

from __future__ import annotations


class ConfigError(ValueError):
    """A bad value in the user's config or command line; the message names the value and what is allowed."""
