"""Where a skill library keeps its files (docs/formats.md, "The skill library on disk").

A library is a folder: ``LIB/domain.pddl`` holds every kept skill, ``LIB/skills/<skill>.json`` is each skill's
full record and ``LIB/skills/<skill>.drl`` its Doosan DRL function, and ``LIB/predicates.yaml`` the user
relations the skills were learned with, when there are any. The lock (:mod:`onedemo.library.lock`) and the commit
journal (:mod:`onedemo.library.commit`) add hidden files beside them.
"""

DOMAIN_FILE = "domain.pddl"
SKILLS_DIR = "skills"
PREDICATES_FILE = "predicates.yaml"
"""The user relations the library's skills were learned with, when there are any (``learn --predicates``)."""
