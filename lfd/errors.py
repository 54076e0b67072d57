"""User-facing errors: the CLI prints them as one line and exits with status 2."""


class LfdUserError(Exception):
    """Bad input from the user (a file, a field, a flag).  The message names the problem and the fix."""
