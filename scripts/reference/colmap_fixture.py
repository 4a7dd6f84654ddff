#!/usr/bin/env python3
"""Writes the COLMAP fixture of crates/nbv-scene/tests/fixtures/colmap/ with pycolmap
(COLMAP's own Python bindings), in text (text/) and binary (bin/) form.

One OPENCV camera (fx 600, fy 610, cx 320.5, cy 240.5 in COLMAP's convention, where
the top-left pixel's centre is (0.5, 0.5); k1 -0.1, k2 0.01, p1 0.001, p2 -0.002) and
three images, world -> camera poses chosen by hand:
  a.png: identity (camera at the origin, looking along world +z);
  b.png: camera centre 1 m along world +x, looking at the origin
         (R rows: x_c = world y, y_c = -world z, z_c = -world x; t = -R c = (0, 0, 1));
  c.png: camera centre (0, 0, -2), 90 deg about the optical axis
         (R = Rz(90 deg): q = (cos 45, 0, 0, sin 45); t = -R c = (0, 0, 2)).

Run: pip install pycolmap==4.2.1 && python3 scripts/reference/colmap_fixture.py
"""
import math
import os
import sys

import numpy as np
import pycolmap

out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
    os.path.dirname(__file__), "..", "..", "crates", "nbv-scene", "tests", "fixtures", "colmap")

rec = pycolmap.Reconstruction()
cam = pycolmap.Camera.create_from_model_name(1, "OPENCV", 600.0, 640, 480)
cam.params = [600.0, 610.0, 320.5, 240.5, -0.1, 0.01, 0.001, -0.002]
rec.add_camera_with_trivial_rig(cam)

s = math.sqrt(0.5)
poses = {
    1: ("a.png", np.eye(3), [0.0, 0.0, 0.0]),
    2: ("b.png", np.array([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]]), [0.0, 0.0, 1.0]),
    3: ("c.png", np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), [0.0, 0.0, 2.0]),
}
for image_id, (name, r, t) in poses.items():
    img = pycolmap.Image(name=name, camera_id=1, image_id=image_id)
    cam_from_world = pycolmap.Rigid3d(pycolmap.Rotation3d(r), np.array(t))
    rec.add_image_with_trivial_frame(img, cam_from_world)

for kind in ("text", "bin"):
    d = os.path.join(out, kind)
    os.makedirs(d, exist_ok=True)
    (rec.write_text if kind == "text" else rec.write_binary)(d)
    print("wrote", d, sorted(os.listdir(d)))
