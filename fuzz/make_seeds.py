#!/usr/bin/env python3
"""Writes the campaign's seed inputs (docs/fuzzing.md) into DIR/<target>/.

The committed corpus (fuzz/corpus/) was grown from these by the long run and
minimised (`scripts/fuzz.sh --cmin`); rerun this only to start afresh:
    python3 fuzz/make_seeds.py fuzz/corpus && scripts/fuzz.sh --cmin
Seeds: the bundled scenes (whole, and trimmed to a few points and views so that
their mutations rank fast), the rustdoc's minimal scene, the error tests' scene
with every optional field, the `--policy`/`--stop`/`--gripper` forms of the docs
and CLI tests, a stop-rule file of every kind, and pose and belief files.
discrete_update takes structured input (arbitrary) and starts from nothing.
"""
import glob
import json
import os
import sys

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "fuzz", "corpus")
ident = {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}
cov = [[1e-4 if r == c and r < 3 else (1e-3 if r == c else 0) for c in range(6)] for r in range(6)]
eye = [[1.0 if r == c else 0.0 for c in range(6)] for r in range(6)]


def w(target, name, obj, indent=None):
    os.makedirs(os.path.join(out, target), exist_ok=True)
    with open(os.path.join(out, target, name), "w") as f:
        f.write(obj if isinstance(obj, str) else json.dumps(obj, indent=indent))


for p in sorted(glob.glob(os.path.join(root, "examples", "scenes", "*.json"))):
    name = os.path.basename(p)[:-5]
    text = open(p).read()
    w("scene", name + ".json", text)
    d = json.loads(text)
    d["object"]["points"] = d["object"]["points"][:4]
    if d["object"].get("normals") is not None:
        d["object"]["normals"] = d["object"]["normals"][:4]
    d["candidates"] = d["candidates"][:3]
    w("scene", name + "-small.json", d)
minimal = {
    "version": 1,
    "camera": {"intrinsics": {"fx": 600, "fy": 600, "cx": 320, "cy": 240, "width": 640, "height": 480},
               "pixel_sigma": 1.0},
    "object": {"pose": {"translation": [0, 0, 0.6], "quaternion": ident}, "covariance": cov,
               "points": [[0.01, 0.02, 0.03]]},
    "candidates": [{"id": "v000", "pose": {"translation": [0, 0, 0], "quaternion": ident}}],
}
w("scene", "minimal.json", minimal)
full = {
    "version": 1,
    "camera": {"intrinsics": {"fx": 600.0, "fy": 600.0, "cx": 320.0, "cy": 240.0, "width": 640, "height": 480},
               "pixel_sigma": 1.0, "near": 0.05,
               "distortion": {"k1": 0.01, "k2": 0.0, "p1": 0.0, "p2": 0.0, "k3": 0.0}},
    "object": {"pose": {"translation": [0.0, 0.0, 0.6], "quaternion": ident}, "covariance": cov,
               "points": [[0.01, 0.02, 0.03], [-0.02, 0.01, 0.0], [0.0, -0.01, 0.02]],
               "normals": [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]},
    "current_view": {"translation": [0, 0, 0], "quaternion": ident},
    "candidates": [{"id": "v%03d" % i, "pose": {"translation": [0.1 * i, 0.0, 0.0], "quaternion": ident}}
                   for i in range(3)],
    "lambda": 0.1,
    "cost": {"translation_weight": 1.0, "rotation_weight": 0.5},
}
w("scene", "full-fields.json", full, indent=1)
rot = dict(full)
rot["candidates"] = [{"id": "r", "pose": {"translation": [0, 0, 0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}]
w("scene", "rotation-matrix.json", rot)

texts = ["greedy", "information-greedy", "random", "gain-cost:0.5", "fixed:a,b", "fixed: v013 , v001",
         "views:5", "cost:2.5", "std:0.001,0.01", "std:0.001,0.01+views:10",
         "psucc:0.9:0.002,0.002,0.002,0.02,0.02,0.02", "psucc:0.9:0.002,0.002,0.002,0.02,0.02,0.02+views:6",
         "views:3+cost:0.5", "0,0,0.08, 0.7071068,0,0,0.7071068",
         "0,0.01,0.08,0.9238795325112867,0,0,0.3826834323650898", "1e-300,-0,1e308,1,0,0,0"]
for i, s in enumerate(texts):
    w("rules_text", "%02d.txt" % i, s)

box = lambda h: {"kind": "box", "d_box_d_xi": eye, "half_widths": h}
rules = [
    {"kind": "max_views", "views": 4},
    {"kind": "max_cost", "cost": 2.5},
    {"kind": "any_of", "rules": [{"kind": "max_views", "views": 4}, {"kind": "max_cost", "cost": 2.5}]},
    {"kind": "direction_std", "groups": [
        {"name": "x", "directions": [[1, 0, 0, 0, 0, 0]], "max_std": 0.001},
        {"name": "rotation", "directions": [[0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]],
         "max_std": 0.01}]},
    {"kind": "success_probability", "region": box([0.01, 0.01, 0.01, None, None, None]),
     "min_probability": 0.9, "estimator": {"kind": "gaussian_lower_bound"}},
    {"kind": "success_probability",
     "region": {"kind": "ellipsoid", "a": [[1e4 if r == c else 0.0 for c in range(6)] for r in range(6)]},
     "min_probability": 0.95,
     "estimator": {"kind": "monte_carlo", "samples": 1000, "seed": 7, "confidence": 0.99, "interval": "wilson"}},
    {"kind": "any_of", "rules": [
        {"kind": "success_probability", "region": box([0.002] * 3 + [0.02] * 3), "min_probability": 0.9,
         "estimator": {"kind": "monte_carlo", "samples": 10, "seed": 1, "confidence": 0.5,
                       "interval": "clopper_pearson"}},
        {"kind": "max_views", "views": 10}]},
    {"kind": "max_cost", "cost": -2},
]
for i, r in enumerate(rules):
    w("stop_json", "%02d.json" % i, r)

poses = [
    {"translation": [0.0, 0.01, 0.08],
     "quaternion": {"w": 0.9238795325112867, "x": 0, "y": 0, "z": 0.3826834323650898}},
    {"translation": [1, 2, 3], "rotation": [[0, -1, 0], [1, 0, 0], [0, 0, 1]]},
    {"translation": [0, 0, 0.6], "quaternion": ident, "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
    {"mean": {"translation": [0, 0, 1], "quaternion": ident}, "covariance": cov},
    {"mean": {"translation": [0, 0, 1], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
     "covariance": [[[1e-12, 1e-6, 1, 1e-10, 1e-4, 1e6][r] if r == c else 0 for c in range(6)] for r in range(6)]},
]
for i, p in enumerate(poses):
    w("pose_file", "%02d.json" % i, p)

# The importers. JSON: a viewpoint set, a belief file, nerfstudio transforms, ROS
# messages (stamped and not), a MegaPose object_data.json.
camera = {"intrinsics": {"fx": 600.0, "fy": 600.0, "cx": 320.0, "cy": 240.0, "width": 640, "height": 480},
          "pixel_sigma": 1.0}
importers = [
    {"version": 1, "camera": camera,
     "candidates": [{"id": "a", "pose": {"translation": [0, 0, -0.5], "quaternion": ident}},
                    {"id": "b", "pose": {"translation": [0.1, 0, -0.5],
                                         "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}]},
    {"version": 1, "pose": {"translation": [0, 0, 1], "quaternion": ident}, "covariance": cov},
    {"camera_model": "OPENCV", "fl_x": 600, "fl_y": 610, "cx": 320.5, "cy": 240.5, "w": 640, "h": 480,
     "k1": -0.1, "k2": 0.01, "p1": 0.001, "p2": -0.002,
     "frames": [{"file_path": "images/frame_00001.png",
                 "transform_matrix": [[0, 0, 1, 1], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1]]},
                {"file_path": "b", "fl_x": 400,
                 "transform_matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]}]},
    {"camera_angle_x": 1.5707963267948966, "w": 800, "h": 800,
     "frames": [{"file_path": "a", "transform_matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 2], [0, 0, 0, 1]]}]},
    {"header": {"seq": 7, "stamp": {"secs": 1, "nsecs": 2}, "frame_id": "table"},
     "pose": {"pose": {"position": {"x": 1.0, "y": 0.0, "z": 0.0},
                       "orientation": {"w": 0.7071067811865476, "x": 0.0, "y": 0.0, "z": 0.7071067811865476}},
              "covariance": [4.0, 0.5, 0, 0, 0, 0, 0.5, 1.0, 0, 0, 0, 0, 0, 0, 0.25, 0, 0, 0,
                             0, 0, 0, 0.04, 0, 0, 0, 0, 0, 0, 0.09, 0, 0, 0, 0, 0, 0, 0.01]}},
    {"pose": {"position": {"x": 0, "y": 0, "z": 1}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}},
     "covariance": [0] * 36},
    [{"label": "obj_000001", "TWO": [[0, 0, 0, 1], [0.1, 0.0, 0.6]]}],
]
for i, d in enumerate(importers):
    w("importers_json", "%02d.json" % i, d)

# COLMAP: the fixtures COLMAP itself wrote (text and binary), and FoundationPose files.
colmap_dir = os.path.join(root, "crates", "nbv-scene", "tests", "fixtures", "colmap")
for kind in ("text", "bin"):
    for name in ("cameras", "images"):
        ext = "txt" if kind == "text" else "bin"
        with open(os.path.join(colmap_dir, kind, "%s.%s" % (name, ext)), "rb") as f:
            data = f.read()
        os.makedirs(os.path.join(out, "colmap"), exist_ok=True)
        with open(os.path.join(out, "colmap", "%s-%s.%s" % (kind, name, ext)), "wb") as f:
            f.write(data)
w("colmap", "ob_in_cam.txt", "1 0 0 0.1\n0 1 0 0\n0 0 1 0.6\n0 0 0 1\n")
w("colmap", "ob_in_cam-3rows.txt", "0 -1 0 0\n1 0 0 0\n0 0 1 0.5\n")

# Meshes: the mesh crate's PLY fixtures (ASCII, binary LE and BE) and an OBJ.
mesh_dir = os.path.join(root, "crates", "mesh", "tests", "fixtures")
for p in sorted(glob.glob(os.path.join(mesh_dir, "*.ply"))):
    with open(p, "rb") as f:
        data = f.read()
    os.makedirs(os.path.join(out, "mesh"), exist_ok=True)
    with open(os.path.join(out, "mesh", os.path.basename(p)), "wb") as f:
        f.write(data)
w("mesh", "tetra.obj", "# a tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
  "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
w("mesh", "quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n")
