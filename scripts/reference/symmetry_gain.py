#!/usr/bin/env python3
"""Brute-force reference for the symmetry-aware gain (issue #13 item 2).

Independent of the Rust crates in every step that matters:

* SE(3) Exp written out here (Rodrigues plus V), xi = [rho; phi], RIGHT perturbation
  T = T_bar * Exp(xi);
* each point's 2x6 Jacobian d(u, v)/d(xi) by CENTRAL FINITE DIFFERENCES of the pinhole
  projection (step 1e-6), never analytically; J = sum H^T H / sigma^2;
* P is an orthonormal basis of the annihilator of the symmetry directions s_k = [o x a; a],
  taken from numpy's SVD (a different basis from the Rust code's named one, so agreement
  also checks basis independence); for two axes through one point the directions are the
  three rotations about that point;
* the efficient information is (P J^-1 P^T)^-1 by plain inversion (J is invertible in these
  scenes), and the gain 1/2 logdet(I + P Sigma P^T I_v) by numpy's slogdet; the gain of a set
  sums the I_v.

Usage:
    symmetry_gain.py            # write crates/nbv/tests/fixtures/symmetry/gains.json
    symmetry_gain.py --check    # recompute and compare with the committed file
"""

import json
import math
import os
import sys

import numpy as np

FD_STEP = 1e-6

FIXTURE = os.path.join(
    os.path.dirname(os.path.abspath(__file__)),
    "..", "..", "crates", "nbv", "tests", "fixtures", "symmetry", "gains.json",
)


def hat(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def so3_exp(phi):
    theta = np.linalg.norm(phi)
    k = hat(phi)
    if theta < 1e-12:
        return np.eye(3) + k
    return np.eye(3) + math.sin(theta) / theta * k + (1 - math.cos(theta)) / theta**2 * k @ k


def se3_exp(xi):
    rho, phi = xi[:3], xi[3:]
    theta = np.linalg.norm(phi)
    k = hat(phi)
    if theta < 1e-12:
        v = np.eye(3) + 0.5 * k
    else:
        v = (np.eye(3) + (1 - math.cos(theta)) / theta**2 * k
             + (theta - math.sin(theta)) / theta**3 * k @ k)
    t = np.eye(4)
    t[:3, :3] = so3_exp(phi)
    t[:3, 3] = v @ rho
    return t


def quat_to_matrix(w, x, y, z):
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def pose(translation, quaternion):
    t = np.eye(4)
    t[:3, :3] = quat_to_matrix(*quaternion)
    t[:3, 3] = translation
    return t


def look_at(eye, target):
    """T_world_camera with the optical axis (z) towards target, x roughly horizontal."""
    z = np.asarray(target, float) - np.asarray(eye, float)
    z /= np.linalg.norm(z)
    up = np.array([0.0, -1.0, 0.0]) if abs(z[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    t = np.eye(4)
    t[:3, :3] = np.column_stack([x, y, z])
    t[:3, 3] = eye
    return t


def matrix_to_quat(r):
    """Hamilton (w, x, y, z), w >= 0 (Shepperd's method)."""
    tr = np.trace(r)
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k]) * 2
        q = [0.0] * 4
        q[0] = (r[k, j] - r[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (r[j, i] + r[i, j]) / s
        q[1 + k] = (r[k, i] + r[i, k]) / s
    if q[0] < 0:
        q = [-v for v in q]
    return q


def project(k, t_camera_world, t_world_object, p_object):
    p = t_camera_world @ t_world_object @ np.append(p_object, 1.0)
    return np.array([k["fx"] * p[0] / p[2] + k["cx"], k["fy"] * p[1] / p[2] + k["cy"]]), p[2]


def information(scene, t_world_camera):
    k = scene["intrinsics"]
    t_cw = np.linalg.inv(t_world_camera)
    t_wo = pose(scene["pose"]["translation"], scene["pose"]["quaternion"])
    j = np.zeros((6, 6))
    seen = 0
    for p in scene["points"]:
        p = np.asarray(p, float)
        uv, depth = project(k, t_cw, t_wo, p)
        # Integer pixels are centres (OpenCV): the image is [-1/2, w - 1/2) x [-1/2, h - 1/2).
        if not (depth > scene["near"] and -0.5 <= uv[0] < k["width"] - 0.5
                and -0.5 <= uv[1] < k["height"] - 0.5):
            continue
        seen += 1
        h = np.zeros((2, 6))
        for i in range(6):
            e = np.zeros(6)
            e[i] = FD_STEP
            plus, _ = project(k, t_cw, t_wo @ se3_exp(e), p)
            minus, _ = project(k, t_cw, t_wo @ se3_exp(-e), p)
            h[:, i] = (plus - minus) / (2 * FD_STEP)
        j += h.T @ h / scene["pixel_sigma"] ** 2
    return j, seen


def symmetry_directions(scene):
    axes = scene["symmetries"]
    dirs = []
    for s in axes:
        a = np.asarray(s["axis"], float)
        a /= np.linalg.norm(a)
        o = np.asarray(s["offset"], float)
        dirs.append(np.concatenate([np.cross(o, a), a]))
    if len(axes) > 1:
        # Axes through one point o: all three rotations about o.
        o = np.asarray(axes[0]["offset"], float)
        dirs = [np.concatenate([np.cross(o, e), e]) for e in np.eye(3)]
    return np.array(dirs)


def annihilator(s):
    """Orthonormal rows spanning {p : p . s_k = 0 for all k}."""
    _, sv, vt = np.linalg.svd(s)
    rank = int(np.sum(sv > 1e-12))
    return vt[rank:]


def gain(p, sigma, info_y):
    sy = p @ sigma @ p.T
    sign, logdet = np.linalg.slogdet(np.eye(p.shape[0]) + sy @ info_y)
    assert sign > 0
    return 0.5 * logdet


def build_scenes():
    base = {
        "intrinsics": {"fx": 600.0, "fy": 600.0, "cx": 320.0, "cy": 240.0,
                       "width": 640, "height": 480},
        "pixel_sigma": 1.0,
        "near": 0.05,
    }
    scenes = []
    # 1. A can: 4 rings of 12 points about the object's z axis, radius 4 cm.
    can_points = [[0.04 * math.cos(2 * math.pi * i / 12), 0.04 * math.sin(2 * math.pi * i / 12),
                   0.03 * h - 0.045] for h in range(4) for i in range(12)]
    scenes.append(dict(base, name="can_z", points=can_points,
                       pose={"translation": [0.0, 0.0, 0.6],
                             "quaternion": [0.9238795325112867, 0.3826834323650898, 0.0, 0.0]},
                       symmetries=[{"axis": [0.0, 0.0, 1.0], "offset": [0.0, 0.0, 0.0]}]))
    # 2. The same can built about a tilted axis through an offset point.
    a = np.array([1.0, 1.0, 0.5]) / np.linalg.norm([1.0, 1.0, 0.5])
    o = np.array([0.01, -0.02, 0.015])
    b = np.cross(a, [0.0, 0.0, 1.0])
    b /= np.linalg.norm(b)
    c = np.cross(a, b)
    tilted = [list(o + 0.04 * math.cos(2 * math.pi * i / 10) * b
                   + 0.04 * math.sin(2 * math.pi * i / 10) * c + (0.03 * h - 0.03) * a)
              for h in range(3) for i in range(10)]
    scenes.append(dict(base, name="can_tilted", points=tilted,
                       pose={"translation": [0.05, -0.02, 0.7],
                             "quaternion": [0.8, 0.2, -0.4, 0.4]},
                       symmetries=[{"axis": list(a * 2.0), "offset": list(o)}]))
    # 3. A sphere (two axes through its centre): 3 rings of a Fibonacci sphere.
    centre = np.array([0.0, 0.01, 0.0])
    n = 40
    sphere = []
    for i in range(n):
        z = 1 - 2 * (i + 0.5) / n
        r = math.sqrt(1 - z * z)
        phi = i * math.pi * (3 - math.sqrt(5))
        sphere.append(list(centre + 0.05 * np.array([r * math.cos(phi), r * math.sin(phi), z])))
    scenes.append(dict(base, name="sphere", points=sphere,
                       pose={"translation": [0.0, 0.0, 0.5], "quaternion": [1.0, 0.0, 0.0, 0.0]},
                       symmetries=[{"axis": [1.0, 0.0, 0.0], "offset": list(centre)},
                                   {"axis": [0.0, 1.0, 0.0], "offset": list(centre)}]))
    for scene in scenes:
        target = np.asarray(scene["pose"]["translation"], float)
        views = []
        for vid, eye in enumerate([[0.0, 0.0, 0.0], [0.3, 0.0, 0.1], [-0.1, 0.35, 0.2],
                                   [0.2, -0.2, 0.3]]):
            t = look_at(np.asarray(eye, float), target)
            views.append({"id": f"v{vid}", "translation": list(t[:3, 3]),
                          "quaternion": matrix_to_quat(t[:3, :3])})
        scene["candidates"] = views
        # A correlated prior, with a large spread along the first symmetry direction.
        rng = np.random.default_rng(13)
        m = rng.uniform(-1, 1, (6, 6))
        sigma = (m @ m.T + np.eye(6)) * 1e-4
        s0 = symmetry_directions(scene)[0]
        sigma += 0.5 * np.outer(s0, s0)
        scene["covariance"] = sigma.tolist()
    return scenes


def expected(scene):
    sigma = np.asarray(scene["covariance"])
    s = symmetry_directions(scene)
    p = annihilator(s)
    infos = []
    out = {"views": []}
    for c in scene["candidates"]:
        t = pose(c["translation"], c["quaternion"])
        j, seen = information(scene, t)
        info_y = np.linalg.inv(p @ np.linalg.inv(j) @ p.T)
        infos.append(info_y)
        ordinary = 0.5 * np.linalg.slogdet(np.eye(6) + sigma @ j)[1]
        out["views"].append({"id": c["id"], "seen": seen, "gain": gain(p, sigma, info_y),
                             "ordinary_gain": ordinary})
    out["set_gain_all"] = gain(p, sigma, sum(infos))
    # Posterior variance of the displacement of the symmetry point (basis-free quantity):
    # rows [I, -[o]x] of the tangent.
    o = np.asarray(scene["symmetries"][0]["offset"], float)
    d = np.hstack([np.eye(3), -hat(o)])
    sy = p @ sigma @ p.T
    post_y = np.linalg.inv(np.linalg.inv(sy) + infos[0])
    # d = D_y p for the y-coordinates of these rows: solve D_y = d p^T (p orthonormal rows,
    # and d annihilates s, so d lies in the row space of p).
    d_y = d @ p.T
    out["first_view_point_std"] = list(np.sqrt(np.diag(d_y @ post_y @ d_y.T)))
    return out


def main():
    scenes = build_scenes()
    doc = {"provenance": "scripts/reference/symmetry_gain.py (numpy, finite-difference "
                         "Jacobians, SVD annihilator basis)",
           "scenes": [{"input": s, "expected": expected(s)} for s in scenes]}
    if "--check" in sys.argv:
        with open(FIXTURE) as f:
            old = json.load(f)
        for a, b in zip(old["scenes"], doc["scenes"]):
            for va, vb in zip(a["expected"]["views"], b["expected"]["views"]):
                assert abs(va["gain"] - vb["gain"]) <= 1e-9 * abs(vb["gain"]), (va, vb)
        print("fixture matches")
        return
    os.makedirs(os.path.dirname(FIXTURE), exist_ok=True)
    with open(FIXTURE, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(f"wrote {os.path.normpath(FIXTURE)}")


if __name__ == "__main__":
    main()
