"""The error a user's bad input raises anywhere in the package."""

from __future__ import annotations


class UsageError(ValueError):
    """A bad argument or an unreadable input (a run folder, a checkpoint), the message naming the key
    and the value; a command prints it as one line and exits with status 1."""
