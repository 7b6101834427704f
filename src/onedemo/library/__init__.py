"""The skill library on disk (docs/formats.md, "The skill library on disk"), read and written as one unit.

The package has four parts, each building on the ones before: :mod:`~onedemo.library.layout` names the files of a
library folder; :mod:`~onedemo.library.lock` serialises writers (and keeps readers off a half-applied write) with
``fcntl.flock`` on ``LIB/.lock``, reentrant within a thread; :mod:`~onedemo.library.commit` changes the library
from one whole state to the next through a staging folder and a redo journal whose atomic rename is the commit
point, and recovers (rolls forward, or cleans up) what a killed writer left at every open; and
:mod:`~onedemo.library.folder` is the API: :func:`load_library` validates every record and :func:`save_library`
refuses a record that would not load back before it commits the new state. This module re-exports the names the
rest of onedemo uses.
"""

from onedemo.library.folder import Library, load_library, save_library
from onedemo.library.layout import DOMAIN_FILE, PREDICATES_FILE, SKILLS_DIR
from onedemo.library.lock import LOCK_TIMEOUT_S, locked

__all__ = [
    "DOMAIN_FILE",
    "LOCK_TIMEOUT_S",
    "PREDICATES_FILE",
    "SKILLS_DIR",
    "Library",
    "load_library",
    "locked",
    "save_library",
]
