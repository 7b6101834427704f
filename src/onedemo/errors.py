"""One exception tree for onedemo.

Bad input (a malformed log, scene, library file or goal) raises an :class:`InputError` that knows the file,
the line and what was expected against what was found; the command line prints it as one line
``error: <file>:<line>: <message>`` and exits with code 2. Outcomes such as "no plan" are data, not errors.
"""

from __future__ import annotations


class OnedemoError(Exception):
    """Base class of every error raised by onedemo."""


class InputError(OnedemoError):
    """Bad input: names the file, the line (0 when the whole file is meant) and what is wrong.

    Args:
        file: The path of the offending file as the user gave it.
        line: 1-based line number, or 0 when no line applies.
        message: What was expected and what was found.
    """

    def __init__(self, file: str, line: int, message: str) -> None:
        self.file = file
        self.line = line
        self.message = message
        super().__init__(f"{file}:{line}: {message}")

    def __reduce__(self) -> tuple[type[InputError], tuple[str, int, str]]:
        """Pickles with its three fields, so the error crosses from a worker process intact."""
        return (type(self), (self.file, self.line, self.message))


def error_line(err: InputError) -> str:
    """``file:line: message`` for a file, ``--argument: message`` for a command-line argument (no line).

    This is the one line the command line prints after ``error:``; the pendant answers a request with it too.
    """
    where = err.file if err.file.startswith("--") else f"{err.file}:{err.line}"
    return " ".join(f"{where}: {err.message}".split())


class LogError(InputError):
    """A demonstration log or scene file is malformed."""


class LibraryError(InputError):
    """A skill library on disk is malformed or cannot be written."""


class GoalError(InputError):
    """A goal given as PDDL facts names unknown predicates or objects."""


class ProgramError(InputError):
    """Robot code that the restricted interpreter refuses to run."""


class VisionError(InputError):
    """A camera file, markers file, events file, video or image folder is missing or malformed."""
