"""Offscreen pictures of the occupant on the seat (PNG), and MJCF export for the viewer.

Rendering uses MuJoCo's own renderer without a screen: ``MUJOCO_GL=osmesa`` (software,
Debian's ``libosmesa6``) unless the caller set ``MUJOCO_GL`` (e.g. ``egl``). MuJoCo reads that
variable when it is first imported, so the picture is made in a fresh Python process.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Mapping

_RENDER_SCRIPT = r"""
import json, sys
import mujoco, numpy as np
from seatmodel.simulator import Simulator
args = json.loads(sys.argv[1])
sim = Simulator(args["parameters"])
renderer = mujoco.Renderer(sim.model, args["height"], args["width"])
cam = mujoco.MjvCamera()
cam.lookat[:] = [0.2, 0.0, 0.42]
cam.distance, cam.azimuth, cam.elevation = 2.1, args["azimuth"], -12.0
renderer.update_scene(sim.data, camera=cam)
img = renderer.render()
renderer.close()
import matplotlib
matplotlib.use("Agg")
import matplotlib.image
matplotlib.image.imsave(args["path"], img)
"""


def render_occupant(path: str | os.PathLike, parameters: Mapping[str, object] | None = None, *,
                    width: int = 800, height: int = 600, azimuth: float = -120.0) -> Path:
    """Render the settled occupant of ``parameters`` (FMU names) to the PNG ``path``."""
    path = Path(path)
    env = dict(os.environ)
    env.setdefault("MUJOCO_GL", "osmesa")
    env.setdefault("PYOPENGL_PLATFORM", env["MUJOCO_GL"])
    args = json.dumps({"parameters": dict(parameters or {}), "width": width, "height": height,
                       "azimuth": azimuth, "path": str(path)})
    proc = subprocess.run([sys.executable, "-c", _RENDER_SCRIPT, args], env=env,
                          capture_output=True, text=True)
    if proc.returncode != 0 or not path.is_file():
        raise RuntimeError(f"rendering failed (MUJOCO_GL={env['MUJOCO_GL']}): "
                           f"{proc.stderr.strip()[-800:]}")
    return path


def export_mjcf(path: str | os.PathLike, parameters: Mapping[str, object] | None = None) -> Path:
    """Write the generated MJCF of ``parameters`` to ``path``; open it with
    ``python -m mujoco.viewer --mjcf=PATH``."""
    from .config import model_config
    from .scene import export_scene

    return export_scene(model_config(parameters), path)
