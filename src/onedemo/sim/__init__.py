"""The simulated cell: MuJoCo physics, a virtual teacher and a restricted interpreter of the generated DRL.

Only this package imports MuJoCo. Rendering is headless: ``MUJOCO_GL`` defaults to ``egl`` here, before any
module of the package can import MuJoCo, and :mod:`onedemo.sim.render` falls back to ``osmesa`` when EGL fails.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
