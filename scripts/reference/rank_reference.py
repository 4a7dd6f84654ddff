#!/usr/bin/env python3
"""Independent reference implementation of nbv view ranking and greedy selection.

Pure Python (standard library only). It shares no code and, where possible, no
formulation with the Rust crates, so that agreement between the two is evidence
that both are right:

* rotations come from Hamilton quaternions (w, x, y, z) through the textbook
  rotation-matrix formula;
* SE(3) Exp is written out here (Rodrigues plus the V matrix), with the
  project convention xi = [rho; phi] and RIGHT perturbation T = T_bar * Exp(xi);
* the measurement Jacobian d(u, v)/d(xi) of the object pose is obtained by
  CENTRAL FINITE DIFFERENCES of the full projection (including lens
  distortion) through Exp, never analytically;
* the gain uses the information form 1/2 [logdet(Lambda + J) - logdet(Lambda)]
  with Lambda = Sigma^-1, not the square-root form 1/2 logdet(I + L^T J L) used
  in Rust; the posterior covariance is (Lambda + J)^-1; all through a Cholesky
  factorisation written here;
* the rotation angle of the motion cost uses atan2 on the rotation matrix
  (Rust uses the relative quaternion);
* greedy selection recomputes f(S + v) - f(S) from sums of information
  matrices at every step (Rust updates a square-root posterior).

Usage:
    rank_reference.py                 # regenerate every fixture in the fixtures dir
    rank_reference.py --check         # recompute and compare with the committed files

The scenes themselves are built by `build_scenes()` below (deterministic, no
random numbers), written as `<name>.json` with an "input" and an "expected"
section.
"""

import json
import math
import os
import sys

# Central-difference step on the tangent (metres / radians). The truncation
# error is O(h^2) and the rounding error O(eps * |uv| / h); with |uv| ~ 1e3 px
# both are ~1e-9 relative at this step, so the reference's J carries about
# eight significant digits.
FD_STEP = 1e-6

# Largest normalized radius trusted for Brown-Conrady (same physical cut-off
# as the camera crate's MAX_NORMALIZED_RADIUS).
MAX_NORMALIZED_RADIUS = 10.0

FIXTURE_DIR = os.path.join(
    os.path.dirname(os.path.abspath(__file__)),
    "..", "..", "crates", "nbv", "tests", "fixtures", "rank",
)


# ----------------------------------------------------------------- linear algebra
def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))]
            for i in range(len(a))]


def mat_vec(a, v):
    return [sum(a[i][k] * v[k] for k in range(len(v))) for i in range(len(a))]


def transpose(a):
    return [list(r) for r in zip(*a)]


def identity(n):
    return [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]


def mat_add(a, b):
    return [[a[i][j] + b[i][j] for j in range(len(a[0]))] for i in range(len(a))]


def cholesky(a):
    """Lower-triangular L with a = L L^T (raises on a non-positive pivot)."""
    n = len(a)
    l = [[0.0] * n for _ in range(n)]
    for j in range(n):
        s = a[j][j] - sum(l[j][k] ** 2 for k in range(j))
        if s <= 0.0:
            raise ValueError("matrix is not positive definite at pivot %d" % j)
        l[j][j] = math.sqrt(s)
        for i in range(j + 1, n):
            l[i][j] = (a[i][j] - sum(l[i][k] * l[j][k] for k in range(j))) / l[j][j]
    return l


def logdet_spd(a):
    l = cholesky(a)
    return 2.0 * sum(math.log(l[i][i]) for i in range(len(a)))


def inverse_spd(a):
    """Inverse of a symmetric positive definite matrix through its Cholesky factor."""
    n = len(a)
    l = cholesky(a)
    inv = []
    for col in range(n):
        e = [1.0 if i == col else 0.0 for i in range(n)]
        # forward: L y = e
        y = [0.0] * n
        for i in range(n):
            y[i] = (e[i] - sum(l[i][k] * y[k] for k in range(i))) / l[i][i]
        # backward: L^T x = y
        x = [0.0] * n
        for i in reversed(range(n)):
            x[i] = (y[i] - sum(l[k][i] * x[k] for k in range(i + 1, n))) / l[i][i]
        inv.append(x)
    inv = transpose(inv)
    return [[0.5 * (inv[i][j] + inv[j][i]) for j in range(n)] for i in range(n)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def norm(a):
    return math.sqrt(dot(a, a))


def hat(v):
    return [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]]


# ----------------------------------------------------------------- SE(3)
def quat_to_matrix(q):
    w, x, y, z = q["w"], q["x"], q["y"], q["z"]
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]


def matrix_to_quat(r):
    """Hamilton quaternion of a rotation matrix (Shepperd's method), w >= 0."""
    tr = r[0][0] + r[1][1] + r[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [0.25 * s, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s]
    elif r[0][0] > r[1][1] and r[0][0] > r[2][2]:
        s = math.sqrt(1.0 + r[0][0] - r[1][1] - r[2][2]) * 2
        q = [(r[2][1] - r[1][2]) / s, 0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s]
    elif r[1][1] > r[2][2]:
        s = math.sqrt(1.0 + r[1][1] - r[0][0] - r[2][2]) * 2
        q = [(r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s]
    else:
        s = math.sqrt(1.0 + r[2][2] - r[0][0] - r[1][1]) * 2
        q = [(r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s]
    if q[0] < 0:
        q = [-c for c in q]
    n = math.sqrt(sum(c * c for c in q))
    return {"w": q[0] / n, "x": q[1] / n, "y": q[2] / n, "z": q[3] / n}


def pose_from_json(p):
    return (quat_to_matrix(p["rotation"]), list(p["translation"]))


def compose(a, b):
    ra, ta = a
    rb, tb = b
    return (mat_mul(ra, rb), [x + y for x, y in zip(mat_vec(ra, tb), ta)])


def inverse(a):
    r, t = a
    rt = transpose(r)
    return (rt, [-x for x in mat_vec(rt, t)])


def transform(a, p):
    r, t = a
    return [x + y for x, y in zip(mat_vec(r, p), t)]


def se3_exp(xi):
    """Exp of xi = [rho; phi]: (Exp(phi), V(phi) rho), written out in closed form."""
    rho, phi = xi[:3], xi[3:]
    theta = norm(phi)
    k = hat(phi)
    k2 = mat_mul(k, k)
    if theta < 1e-8:
        a, b, c = 1.0, 0.5, 1.0 / 6.0
    else:
        a = math.sin(theta) / theta
        b = (1.0 - math.cos(theta)) / theta ** 2
        c = (theta - math.sin(theta)) / theta ** 3
    i3 = identity(3)
    r = [[i3[i][j] + a * k[i][j] + b * k2[i][j] for j in range(3)] for i in range(3)]
    v = [[i3[i][j] + b * k[i][j] + c * k2[i][j] for j in range(3)] for i in range(3)]
    return (r, mat_vec(v, rho))


def rotation_angle(ra, rb):
    """Angle of ra^T rb in [0, pi], from atan2(|axis part|, cos part)."""
    r = mat_mul(transpose(ra), rb)
    cos_part = 0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0)
    axis = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]]
    sin_part = 0.5 * norm(axis)
    return math.atan2(sin_part, cos_part)


# ----------------------------------------------------------------- camera
def lens_domain_s(d):
    """Largest s = r^2 at which r * f(r^2) is still increasing (capped)."""
    cap = MAX_NORMALIZED_RADIUS ** 2
    if d is None:
        return math.inf
    k1, k2, k3 = d["k1"], d["k2"], d["k3"]

    def slope(s):  # d/dr [r f(r^2)] = 1 + 3 k1 s + 5 k2 s^2 + 7 k3 s^3
        return 1.0 + 3 * k1 * s + 5 * k2 * s * s + 7 * k3 * s ** 3

    steps = 20000
    prev = 0.0
    for i in range(1, steps + 1):
        s = cap * i / steps
        if slope(s) <= 0.0:
            lo, hi = prev, s
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                if slope(mid) > 0.0:
                    lo = mid
                else:
                    hi = mid
            return lo
        prev = s
    return cap


def distort(d, x, y):
    if d is None:
        return x, y
    s = x * x + y * y
    f = 1 + d["k1"] * s + d["k2"] * s * s + d["k3"] * s ** 3
    xd = x * f + 2 * d["p1"] * x * y + d["p2"] * (s + 2 * x * x)
    yd = y * f + d["p1"] * (s + 2 * y * y) + 2 * d["p2"] * x * y
    return xd, yd


def pixel(cam, p_camera):
    x, y, z = p_camera
    xd, yd = distort(cam.get("distortion"), x / z, y / z)
    return [cam["fx"] * xd + cam["cx"], cam["fy"] * yd + cam["cy"]]


def visibility(cam, t_camera_object, p_object, n_object):
    """The camera crate's visibility rules, tested in its order."""
    p_c = transform(t_camera_object, p_object)
    if p_c[2] <= cam["near_m"]:
        return "behind_near"
    x, y = p_c[0] / p_c[2], p_c[1] / p_c[2]
    if cam.get("distortion") is not None and not (x * x + y * y < lens_domain_s(cam["distortion"])):
        return "outside_lens_domain"
    u, v = pixel(cam, p_c)
    # Integer pixels are centres (OpenCV): the image is [-1/2, w - 1/2) x [-1/2, h - 1/2).
    if not (-0.5 <= u < cam["width"] - 0.5 and -0.5 <= v < cam["height"] - 0.5):
        return "outside_image"
    if n_object is not None:
        centre = transform(inverse(t_camera_object), [0.0, 0.0, 0.0])
        if dot(n_object, [c - p for c, p in zip(centre, p_object)]) <= 0.0:
            return "back_facing"
    return "seen"


def d_uv_d_xi_fd(cam, t_camera_world, t_world_object, p_object):
    """2x6 Jacobian of the pixel w.r.t. the object pose T_wo * Exp(xi), by central differences."""
    cols = []
    for k in range(6):
        uv = []
        for sign in (1.0, -1.0):
            xi = [0.0] * 6
            xi[k] = sign * FD_STEP
            t_co = compose(t_camera_world, compose(t_world_object, se3_exp(xi)))
            uv.append(pixel(cam, transform(t_co, p_object)))
        cols.append([(uv[0][i] - uv[1][i]) / (2 * FD_STEP) for i in range(2)])
    return transpose(cols)


# ----------------------------------------------------------------- ranking
def view_information(scene, t_world_camera):
    cam = scene["camera"]
    t_world_object = pose_from_json(scene["t_world_object"])
    t_camera_world = inverse(t_world_camera)
    t_camera_object = compose(t_camera_world, t_world_object)
    normals = scene.get("normals")
    j = [[0.0] * 6 for _ in range(6)]
    seen = 0
    counts = {}
    inv_var = 1.0 / scene["sigma_px"] ** 2
    for i, p in enumerate(scene["points"]):
        n = normals[i] if normals is not None else None
        vis = visibility(cam, t_camera_object, p, n)
        counts[vis] = counts.get(vis, 0) + 1
        if vis != "seen":
            continue
        seen += 1
        h = d_uv_d_xi_fd(cam, t_camera_world, t_world_object, p)
        for a in range(6):
            for b in range(6):
                j[a][b] += inv_var * (h[0][a] * h[0][b] + h[1][a] * h[1][b])
    return j, seen, counts


def gain_nats(precision, j):
    """1/2 [logdet(Lambda + J) - logdet(Lambda)]: the information form."""
    return 0.5 * (logdet_spd(mat_add(precision, j)) - logdet_spd(precision))


def motion_cost(scene, t_world_camera):
    current = scene.get("current_view")
    if current is None:
        return 0.0
    r_c, t_c = pose_from_json(current)
    r_v, t_v = t_world_camera
    w = scene["cost"]
    distance = norm([a - b for a, b in zip(t_v, t_c)])
    return w["translation_weight"] * distance + w["rotation_weight"] * rotation_angle(r_c, r_v)


def rank(scene):
    sigma = scene["covariance"]
    precision = inverse_spd(sigma)
    lam = scene["lambda"]
    views = []
    infos = []
    for cand in scene["candidates"]:
        t_wc = pose_from_json(cand["t_world_camera"])
        j, seen, counts = view_information(scene, t_wc)
        infos.append(j)
        g = gain_nats(precision, j)
        c = motion_cost(scene, t_wc)
        post = inverse_spd(mat_add(precision, j))
        views.append({
            "id": cand["id"],
            "gain_nats": g,
            "cost": c,
            "score": g - lam * c,
            "seen": seen,
            "visibility_counts": counts,
            "posterior_std": [math.sqrt(post[i][i]) for i in range(6)],
        })
    order = sorted(range(len(views)), key=lambda i: (-views[i]["score"], views[i]["id"]))
    prior_entropy = 0.5 * (6 * math.log(2 * math.pi * math.e) + logdet_spd(sigma))
    return [views[i] for i in order], infos, precision, prior_entropy


def greedy(scene, infos, precision, k):
    """Plain greedy on f(S + v) - f(S) - lambda c(v), recomputed from sums."""
    lam = scene["lambda"]
    ids = [c["id"] for c in scene["candidates"]]
    costs = [motion_cost(scene, pose_from_json(c["t_world_camera"])) for c in scene["candidates"]]
    chosen = []
    total_j = [[0.0] * 6 for _ in range(6)]
    f_s = 0.0
    picks = []
    for _ in range(min(k, len(ids))):
        best = None
        for v in range(len(ids)):
            if v in chosen:
                continue
            f_sv = gain_nats(precision, mat_add(total_j, infos[v]))
            score = (f_sv - f_s) - lam * costs[v]
            key = (-score, ids[v])
            if best is None or key < best[0]:
                best = (key, v, f_sv)
        _, v, f_sv = best
        picks.append({"id": ids[v], "marginal_gain_nats": f_sv - f_s, "cost": costs[v]})
        chosen.append(v)
        total_j = mat_add(total_j, infos[v])
        f_s = f_sv
    post = inverse_spd(mat_add(precision, total_j))
    return {
        "picks": picks,
        "total_gain_nats": f_s,
        "posterior_std": [math.sqrt(post[i][i]) for i in range(6)],
    }


def expected(scene):
    ranking, infos, precision, prior_entropy = rank(scene)
    out = {"prior_entropy_nats": prior_entropy, "ranking": ranking}
    if "select_k" in scene:
        out["greedy"] = greedy(scene, infos, precision, scene["select_k"])
    return out


# ----------------------------------------------------------------- scenes
def look_at(position, target, down=(0.0, 0.0, -1.0)):
    """t_world_camera of an OpenCV camera at `position` looking at `target`."""
    z = [t - p for t, p in zip(target, position)]
    z = [c / norm(z) for c in z]
    x = cross(list(down), z)
    if norm(x) < 1e-9:
        x = cross([0.0, 1.0, 0.0], z)
    x = [c / norm(x) for c in x]
    y = cross(z, x)
    r = transpose([x, y, z])  # columns are the camera axes in the world
    return {"rotation": matrix_to_quat(r), "translation": list(position)}


def box_surface(half, per_edge):
    """Points on the six faces of an axis-aligned box, with outward normals."""
    pts, nrm = [], []
    ticks = [(-1 + 2 * (i + 0.5) / per_edge) for i in range(per_edge)]
    for axis in range(3):
        for sign in (-1.0, 1.0):
            for a in ticks:
                for b in ticks:
                    p = [0.0, 0.0, 0.0]
                    others = [i for i in range(3) if i != axis]
                    p[axis] = sign * half[axis]
                    p[others[0]] = a * half[others[0]]
                    p[others[1]] = b * half[others[1]]
                    n = [0.0, 0.0, 0.0]
                    n[axis] = sign
                    pts.append(p)
                    nrm.append(n)
    return pts, nrm


def fibonacci_sphere(n, radius):
    golden = math.pi * (3.0 - math.sqrt(5.0))
    out = []
    for i in range(n):
        z = 1.0 - 2.0 * (i + 0.5) / n
        r = math.sqrt(1.0 - z * z)
        out.append([radius * r * math.cos(golden * i), radius * r * math.sin(golden * i), radius * z])
    return out


def build_scenes():
    scenes = {}
    base_cam = {"fx": 600.0, "fy": 600.0, "cx": 320.0, "cy": 240.0,
                "width": 640, "height": 480, "near_m": 0.1, "distortion": None}
    target = [0.2, -0.1, 0.5]
    t_wo = {"rotation": matrix_to_quat(se3_exp([0, 0, 0, 0.1, -0.2, 0.3])[0]),
            "translation": target}

    # 1. A box with normals, pinhole camera, diagonal prior, no current view.
    pts, nrm = box_surface([0.10, 0.06, 0.04], 3)
    cands = []
    for i, pos in enumerate(fibonacci_sphere(10, 0.8)):
        cands.append({"id": "sphere-%02d" % i,
                      "t_world_camera": look_at([p + t for p, t in zip(pos, target)], target)})
    # Looking away from the object: sees nothing.
    away = look_at([target[0] + 0.8, target[1], target[2]], [target[0] + 2.0, target[1], target[2]])
    cands.append({"id": "looks-away", "t_world_camera": away})
    # An exact duplicate of sphere-03 under another id: a tie broken by id.
    cands.append({"id": "dup-of-sphere-03", "t_world_camera": cands[3]["t_world_camera"]})
    # Object closer than the near plane is impossible here; put one camera
    # inside the box instead (every point behind or back-facing).
    cands.append({"id": "inside-box", "t_world_camera": look_at(target, [target[0], target[1], target[2] + 1.0])})
    scenes["box_pinhole"] = {
        "camera": base_cam,
        "sigma_px": 1.5,
        "t_world_object": t_wo,
        "covariance": [[(0.02 ** 2 if i < 3 else 0.05 ** 2) if i == j else 0.0 for j in range(6)]
                       for i in range(6)],
        "points": pts,
        "normals": nrm,
        "current_view": None,
        "lambda": 0.0,
        "cost": {"translation_weight": 1.0, "rotation_weight": 1.0},
        "candidates": cands,
        "select_k": 3,
    }

    # 2. Points without normals, Brown-Conrady distortion, correlated prior,
    #    a current view and a motion cost.
    cam = dict(base_cam)
    cam["distortion"] = {"k1": -0.12, "k2": 0.03, "p1": 4e-4, "p2": -2e-4, "k3": 0.0}
    pts2 = [[0.08 * p[0], 0.08 * p[1], 0.08 * p[2]] for p in fibonacci_sphere(40, 1.0)]
    l = [[0.03, 0, 0, 0, 0, 0],
         [0.004, 0.025, 0, 0, 0, 0],
         [-0.002, 0.003, 0.02, 0, 0, 0],
         [0.001, 0.0, 0.002, 0.06, 0, 0],
         [0.0, -0.003, 0.0, 0.01, 0.05, 0],
         [0.002, 0.0, -0.001, -0.005, 0.008, 0.04]]
    cov = mat_mul(l, transpose(l))
    cands2 = []
    for i, pos in enumerate(fibonacci_sphere(12, 0.6)):
        cands2.append({"id": "v%02d" % i,
                       "t_world_camera": look_at([p + t for p, t in zip(pos, target)], target)})
    # Too close: the object fills (and overflows) the image.
    cands2.append({"id": "close", "t_world_camera": look_at([target[0], target[1] - 0.15, target[2]], target)})
    scenes["sphere_distorted"] = {
        "camera": cam,
        "sigma_px": 0.8,
        "t_world_object": t_wo,
        "covariance": cov,
        "points": pts2,
        "normals": None,
        "current_view": cands2[0]["t_world_camera"],
        "lambda": 0.5,
        "cost": {"translation_weight": 2.0, "rotation_weight": 0.3},
        "candidates": cands2,
        "select_k": 4,
    }

    # 3. One point, one frontal view: a closed form is available in Rust.
    scenes["single_point"] = {
        "camera": base_cam,
        "sigma_px": 1.0,
        "t_world_object": {"rotation": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0},
                           "translation": [0.0, 0.0, 2.0]},
        "covariance": [[0.01 if i == j else 0.0 for j in range(6)] for i in range(6)],
        "points": [[0.05, -0.02, 0.0]],
        "normals": None,
        "current_view": {"rotation": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0},
                         "translation": [0.0, 0.0, 0.0]},
        "lambda": 0.1,
        "cost": {"translation_weight": 1.0, "rotation_weight": 1.0},
        "candidates": [
            {"id": "front", "t_world_camera": {"rotation": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0},
                                               "translation": [0.0, 0.0, 0.0]}},
            {"id": "shifted", "t_world_camera": {"rotation": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0},
                                                 "translation": [0.3, 0.0, 0.0]}},
        ],
        "select_k": 2,
    }
    return scenes


PROVENANCE = (
    "Generated by scripts/reference/rank_reference.py (pure-Python reference: "
    "finite-difference Jacobians through SE(3) Exp, information-form gain, own "
    "Cholesky). Do not edit by hand; regenerate with NBV_REGENERATE_FIXTURES=1 "
    "cargo test -p nbv --test it rank_golden, or run the script."
)


def main():
    check = "--check" in sys.argv
    os.makedirs(FIXTURE_DIR, exist_ok=True)
    status = 0
    for name, scene in sorted(build_scenes().items()):
        doc = {"provenance": PROVENANCE, "name": name, "input": scene, "expected": expected(scene)}
        path = os.path.join(FIXTURE_DIR, name + ".json")
        text = json.dumps(doc, indent=1, sort_keys=True) + "\n"
        if check:
            with open(path) as f:
                old = f.read()
            if old != text:
                print("differs: %s" % path)
                status = 1
        else:
            with open(path, "w") as f:
                f.write(text)
            print("wrote %s" % path)
    return status


if __name__ == "__main__":
    sys.exit(main())
