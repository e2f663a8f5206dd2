"""Names that become paths: the scenario's ``name`` and every ``booms[].name`` (file names, report anchors,
recording entity paths) match :data:`SAFE_NAME_PATTERN` (``docs/scenarios.md``, "Names")."""

from __future__ import annotations

import re

from scenarios.tables import ScenarioError, show_value

#: Scenario and boom names (they become file names and entity paths): letters, digits, ``_ . -``, not starting
#: with a dot, 1 to 100 characters. Match with ``re.fullmatch`` (``$`` alone would admit a trailing newline).
SAFE_NAME_PATTERN = r"^[A-Za-z0-9_-][A-Za-z0-9_.-]{0,99}$"
_SAFE_NAME_RE = re.compile(SAFE_NAME_PATTERN)


def is_safe_name(value: object) -> bool:
    """True if ``value`` is a string matching :data:`SAFE_NAME_PATTERN` (safe as one path component)."""
    return isinstance(value, str) and _SAFE_NAME_RE.fullmatch(value) is not None


def check_safe_name(value: object, key: str) -> str:
    """Return ``value`` if it is a safe name, else raise ScenarioError naming ``key``.

    Safe: 1-100 characters from letters, digits, ``_``, ``.``, ``-``, not starting with a dot, so never a path
    separator, ``..``, an absolute path, a hidden file, a NUL byte or whitespace.
    """
    if not is_safe_name(value):
        raise ScenarioError(
            f"{key}: must be 1-100 characters of letters, digits, '_', '.', '-', not starting with '.' "
            f"(pattern {SAFE_NAME_PATTERN}), got {show_value(value)}"
        )
    return value  # type: ignore[return-value]
