"""The exceptions of posh. Their messages are the CLI's (file, line and field for scenes)."""


class PoshError(Exception):
    """Base class of every error posh raises for bad input."""


class SceneError(PoshError, ValueError):
    """A scene file or scene that is invalid; ``file``, ``line`` (0 if none) and ``field``
    say where, and str() is the CLI's ``file:line: field: message``."""

    file = ""
    line = 0
    field = ""


class ParameterError(PoshError, ValueError):
    """An unknown planner, planner parameter or scene family, or a value out of its range."""


class BenchError(ParameterError):
    """Invalid benchmark input (planners, parameters, settings file ``file:line: ...``) or
    shards that do not merge."""
