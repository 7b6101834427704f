"""The simulated cell: MuJoCo physics, a virtual teacher and a restricted interpreter of the generated DRL.

Only this package imports MuJoCo. Rendering is headless: ``MUJOCO_GL`` defaults to ``egl``, chosen here before
any module of the package can import MuJoCo. MuJoCo's import fails outright when the requested backend's
library is missing, so a requested ``egl`` or ``osmesa`` whose library cannot be found is replaced by the other
one when that exists, else by ``disable`` (physics works, images are skipped); :mod:`onedemo.sim.render` also
falls back from EGL to OSMesa when making a context fails.
"""

import ctypes.util
import os

_LIBRARIES = {"egl": "EGL", "osmesa": "OSMesa"}


def _choose_backend() -> None:
    requested = os.environ.setdefault("MUJOCO_GL", "egl").lower().strip()
    if requested not in _LIBRARIES or ctypes.util.find_library(_LIBRARIES[requested]):
        return
    usable = [name for name, library in _LIBRARIES.items() if ctypes.util.find_library(library)]
    os.environ["MUJOCO_GL"] = usable[0] if usable else "disable"


_choose_backend()
