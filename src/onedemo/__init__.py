"""onedemo: teach a robot a reusable, planner-ready skill with one kinaesthetic demonstration.

The package implements "Symbolic representation of what robots are taught in one demonstration"
(Robotics and Autonomous Systems, 2023): a semantic network of the scene is kept up to date during a
demonstration, the triplets that changed between the start and the end of a skill give its PDDL effects
and preconditions, and the demonstrated waypoints are stored in the reference frame that makes the skill
reusable and emitted as robot code.
"""

__version__ = "0.1.0"
