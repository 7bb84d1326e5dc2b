"""How the command line reports a user's mistake: one line on stderr and a non-zero exit."""

from __future__ import annotations


class UserError(Exception):
    """A mistake in what the user asked for (bad flag value, unknown id); printed without traceback."""
