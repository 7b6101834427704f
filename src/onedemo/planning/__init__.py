"""Planning with taught skills: PDDL text, problems from scenes, planners, validation, diagnosis."""
