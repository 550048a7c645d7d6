"""Errors a user can cause and fix; the CLI prints them as one line, without a traceback."""


class TwinError(Exception):
    """A problem the user can act on: bad input, a missing file, a busy port, a failing participant."""
