"""Value checks every schema shares, and the train config's value types.

rl_games (and SAC, rsl_rl, skrl) read the train values without checking them, so a `learning_rate=fast` would fail
as a traceback after the simulator loaded; `check_value_types` checks them with the keys, before any work.
"""

from __future__ import annotations

from typing import Any

from isaacgym_envs.utils.errors import ConfigError


def require_positive(owner: str, **values: float) -> None:
    """One line for the first of `values` that is None or <= 0, named `owner.name` (`name` at the top level)."""
    for name, value in values.items():
        if value is None or value <= 0:
            key = f"{owner}.{name}" if owner else name
            raise ConfigError(f"{key}={value} is not allowed: it must be > 0")


NUMBER = float  # an int or a float (never a bool)
_TYPE_WORDS = {NUMBER: "a number", int: "an integer", bool: "true or false", str: "a string",
               dict: "a mapping (key: value)", list: "a list"}


def type_problem(value: Any, expected: Any) -> str | None:
    """What `value` should be instead ('a number', 'an integer', ...), or None if it is a value of type `expected`.

    `expected`: NUMBER (int or float), int, bool, str, dict, list, or a tuple of allowed types and literal values
    (None among them allows null). bool is never a number, and a number is never a bool.
    """
    choices = expected if isinstance(expected, tuple) else (expected,)
    for choice in choices:
        if isinstance(choice, type):
            if choice is bool and isinstance(value, bool):
                return None
            if choice in (NUMBER, int) and isinstance(value, bool):
                continue
            if isinstance(value, (int, float) if choice is NUMBER else choice):
                return None
            if choice in (dict, list) and value is None:  # an empty YAML section
                return None
        elif value == choice and type(value) is type(choice):
            return None
    words = [_TYPE_WORDS.get(c, getattr(c, "__name__", str(c))) if isinstance(c, type) else
             ("null" if c is None else repr(c)) for c in choices]
    return " or ".join(words)


def check_value_types(values: dict, types: dict[str, Any], prefix: str, source: str) -> None:
    """One line for the first value of `values` whose type is not its entry in `types` (keys not in it: unchecked)."""
    for key, value in values.items():
        if key in types:
            wanted = type_problem(value, types[key])
            if wanted is not None:
                raise ConfigError(f"{prefix}.{key}={value!r} is not allowed: it must be {wanted} ({source})")


_ANNOTATION_TYPES = {"float": NUMBER, "int": int, "bool": bool, "str": str, "dict": dict, "list": list, "tuple": list,
                     "None": None}


def annotation_type(annotation: Any) -> Any:
    """The `type_problem` spec of a simple annotation ('float', 'dict | None', int, ...), for libraries whose
    signatures or config dataclasses carry the types (rsl_rl, skrl); None for anything else (left unchecked)."""
    text = annotation if isinstance(annotation, str) else getattr(annotation, "__name__", str(annotation))
    parts = []
    for part in text.replace("Optional[", "None | ").replace("]", "").split("|"):
        name = part.strip().split("[", 1)[0]
        if name not in _ANNOTATION_TYPES:
            return None
        parts.append(_ANNOTATION_TYPES[name])
    return tuple(parts) if len(parts) > 1 else parts[0]


def task_value_problem(key: str, value: Any, yaml_value: Any, source: str) -> None:
    """One line if a command-line `task.KEY=value` is not of the kind of the task YAML's value there (a number stays
    a number, true/false stays a bool, a list a list, a mapping a mapping); strings and nulls in the YAML are left to
    the task's schema, which checks every value again once the task module is imported."""
    if isinstance(yaml_value, bool):
        spec: Any = bool
    elif isinstance(yaml_value, (int, float)):
        spec = NUMBER
    elif isinstance(yaml_value, (list, dict)):
        spec = type(yaml_value)
    else:
        return
    wanted = type_problem(value, spec)
    if spec is bool and type(value) is int and value in (0, 1):  # the schema's bool takes 0 and 1 as well
        return
    if wanted is not None and not (spec in (list, dict) and value is None):
        raise ConfigError(f"{key}={value!r} is not allowed: it must be {wanted}, as in {source} ({yaml_value!r})")
