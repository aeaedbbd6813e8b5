"""The one exception a user's mistake raises: its message is one line that says what to change."""


class CogmapError(Exception):
    """Bad config, a missing prerequisite, a checkpoint that does not fit: printed as one line."""
