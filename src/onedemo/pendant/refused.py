"""A request the pendant refuses, and the one line that says why.

Routes answer a :class:`PendantError` with its HTTP status and ``{"error": "<one line>"}``. Bad input found by
onedemo's own readers (an :class:`onedemo.errors.InputError`) reads exactly as the command line prints it
(:func:`onedemo.errors.error_line`, without the ``error:`` prefix), so a script and a terminal see the same message.
"""

from __future__ import annotations


class PendantError(Exception):
    """A request the session refuses: the one-line message and the HTTP status to answer with."""

    def __init__(self, message: str, status: int = 400) -> None:
        super().__init__(message)
        self.message = message
        self.status = status
