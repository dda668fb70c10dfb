"""The report's interactive 3-D view: the scene's GLB, the vendored three.js viewer and
the report section that shows them.

A page opened from disk (file://) may not fetch files or load ES modules in Chromium,
so the viewer is one classic script (``assets/viewer.js``: three.js, OrbitControls and
GLTFLoader bundled by ``assets/build_viewer.sh``) and the GLB travels base64-encoded in
``viewer/scene.js``, which sets ``window.AMDESIGN_SCENE``. ``scene.glb`` is written too,
for other glTF viewers.
"""

from __future__ import annotations

import base64
import json
from importlib import resources
from pathlib import Path

import numpy as np

from amdesign.report.document import Section, angles
from amdesign.report.scene import Layer, SceneInputs, build_scene, scene_glb
from amdesign.robot import Robot

VIEWER_FILES = ("viewer.js", "three.LICENSE")
"""Vendored assets copied into ``<report>/viewer/``."""

VIEW_DIRECTION_BODY = np.array([0.35, -1.2, 0.55])
"""Where the camera starts, seen from the scene's centre, body frame (front-left, above)."""


def asset_bytes(name: str) -> bytes:
    """A vendored viewer asset (package data under ``amdesign/report/assets``)."""
    return resources.files("amdesign.report").joinpath("assets", name).read_bytes()


def scene_script(glb: bytes, layers: list[Layer]) -> str:
    """``scene.js``: the GLB as base64 and the layer toggles, as one classic script."""
    d = VIEW_DIRECTION_BODY
    doc = {
        "glb": base64.b64encode(glb).decode("ascii"),
        "layers": [{"name": x.name, "label": x.label, "visible": x.visible, "xray": x.xray}
                   for x in layers],
        "up": [0, 1, 0],
        "view": [float(d[0]), float(d[2]), float(-d[1])],  # body z-up -> glTF y-up
    }
    return "window.AMDESIGN_SCENE = " + json.dumps(doc, separators=(",", ":")) + ";\n"


def write_viewer(folder: Path, glb: bytes, layers: list[Layer]) -> list[str]:
    """Write ``viewer/`` (viewer.js, its licence, scene.js) and ``scene.glb`` into ``folder``;
    returns their paths relative to ``folder``."""
    out = folder / "viewer"
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for name in VIEWER_FILES:
        (out / name).write_bytes(asset_bytes(name))
        files.append(f"viewer/{name}")
    (out / "scene.js").write_text(scene_script(glb, layers), encoding="ascii")
    (folder / "scene.glb").write_bytes(glb)
    return files + ["viewer/scene.js", "scene.glb"]


def viewer_section(robot: Robot, inputs: SceneInputs, folder: Path
                   ) -> tuple[Section, list[str], dict]:
    """The "3-D view" section: builds the scene, writes the viewer files into ``folder``;
    returns the section, the files written and the numbers for report.json."""
    scene, layers = build_scene(robot, inputs)
    glb = scene_glb(scene)
    files = write_viewer(folder, glb, layers)
    sizes = {f: (folder / f).stat().st_size for f in files}
    section = Section(
        id="view3d", title="3-D view",
        paragraphs=[
            f"The vehicle and arm from the URDF at the contact pose q = "
            f"{angles(inputs.q_contact, units=robot.joint_units)} (the one contact pose of "
            "the report), with the "
            "layers below; drag to orbit, scroll to zoom, right-drag to pan. "
            "Body frame: x (red) towards the wall, z up. The scene is also "
            "in scene.glb (glTF).",
        ],
        viewer={"scene": "viewer/scene.js", "script": "viewer/viewer.js",
                "layers": [x.label for x in layers]},
    )
    data = {"layers": [x.name for x in layers], "contact_config_rad": inputs.q_contact,
            "bytes": sizes, "total_bytes": int(sum(sizes.values()))}
    return section, files, data
