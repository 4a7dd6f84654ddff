#!/usr/bin/env python3
"""Vectorised numpy version of nbv ranking, for a speed comparison with Rust.

Same scene as `crates/nbv/benches/rank.rs` (about M = 1000 points on the faces
of a 0.2 x 0.15 x 0.1 m box with outward normals, N = 10000 pinhole cameras on
a 0.8 m Fibonacci sphere looking at it, sigma_px = 1, diagonal prior) and the
same computation: visibility (near plane, image bounds, facing), the analytic
reduced Jacobian G = [A, -A [q]x] accumulated as sum G^T G / sigma^2, rotated
once per view, gain 1/2 logdet(I + L^T J L) and posterior standard deviations,
then a sort by score. Views are processed in batches, vectorised over views and
points.

Usage: numpy_rank_bench.py [--points M] [--views N] [--batch B] [--repeat R]
Prints wall-clock and CPU ns per view-point (best of R runs).
"""

import argparse
import math
import time

import numpy as np


def fibonacci(n):
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    a = math.pi * (3.0 - math.sqrt(5.0)) * np.arange(n)
    return np.stack([r * np.cos(a), r * np.sin(a), z], axis=1)


def box_points(m):
    half = np.array([0.1, 0.075, 0.05])
    per_face = -(-m // 6)
    side = int(math.ceil(math.sqrt(per_face)))
    pts, nrm = [], []
    for axis in range(3):
        others = [i for i in range(3) if i != axis]
        for sign in (-1.0, 1.0):
            for a in range(side):
                for b in range(side):
                    if len(pts) == m:
                        break
                    p = np.zeros(3)
                    p[axis] = sign * half[axis]
                    p[others[0]] = (-1 + 2 * (a + 0.5) / side) * half[others[0]]
                    p[others[1]] = (-1 + 2 * (b + 0.5) / side) * half[others[1]]
                    n = np.zeros(3)
                    n[axis] = sign
                    pts.append(p)
                    nrm.append(n)
    return np.array(pts), np.array(nrm)


def look_at(eyes, target):
    z = target[None, :] - eyes
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    down = np.array([0.0, 0.0, -1.0])
    x = np.cross(down[None, :], z)
    bad = np.linalg.norm(x, axis=1) < 1e-9
    x[bad] = np.cross(np.array([0.0, 1.0, 0.0])[None, :], z[bad])
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=2)  # (N, 3, 3): columns are camera axes


def rank(points, normals, r_wc, t_wc, t_wo, cov, cam, sigma_px, batch):
    fx, fy, cx, cy, w, h, near = cam
    l = np.linalg.cholesky(cov)
    n = r_wc.shape[0]
    gains = np.empty(n)
    stds = np.empty((n, 6))
    seen_counts = np.empty(n, dtype=np.int64)
    eye6 = np.eye(6)
    for s in range(0, n, batch):
        r = r_wc[s:s + batch]                      # (B,3,3)
        t = t_wc[s:s + batch]                      # (B,3)
        r_co = np.transpose(r, (0, 2, 1))          # object has identity rotation here
        t_co = np.einsum("bij,bj->bi", r_co, t_wo[None, :] - t)
        q = np.matmul(points[None], r_co.transpose(0, 2, 1))  # (B,M,3)
        pc = q + t_co[:, None, :]
        z = pc[..., 2]
        in_front = z > near
        inv_z = 1.0 / np.where(in_front, z, 1.0)
        xn = pc[..., 0] * inv_z
        yn = pc[..., 1] * inv_z
        u = fx * xn + cx
        v = fy * yn + cy
        centre = np.einsum("bji,bj->bi", r_co, -t_co)  # camera centre, object frame
        facing = (np.matmul(normals[None], centre[:, :, None])[..., 0]
                  - np.sum(normals * points, axis=1)[None]) > 0
        # Integer pixels are centres (OpenCV): the image is [-1/2, w - 1/2) x [-1/2, h - 1/2).
        vis = in_front & (u >= -0.5) & (u < w - 0.5) & (v >= -0.5) & (v < h - 0.5) & facing
        wgt = vis / sigma_px
        a_uu = wgt * fx * inv_z
        a_uz = -a_uu * xn
        a_vv = wgt * fy * inv_z
        a_vz = -a_vv * yn
        qx, qy, qz = q[..., 0], q[..., 1], q[..., 2]
        zero = np.zeros_like(a_uu)
        gu = np.stack([a_uu, zero, a_uz, qy * a_uz, qz * a_uu - qx * a_uz, -qy * a_uu], axis=-1)
        gv = np.stack([zero, a_vv, a_vz, qy * a_vz - qz * a_vv, -qx * a_vz, qx * a_vv], axis=-1)
        jr = np.matmul(gu.transpose(0, 2, 1), gu) + np.matmul(gv.transpose(0, 2, 1), gv)
        blk = np.zeros((r.shape[0], 6, 6))
        blk[:, :3, :3] = r_co
        blk[:, 3:, 3:] = r_co
        j = np.matmul(np.matmul(blk.transpose(0, 2, 1), jr), blk)
        m = eye6[None] + np.matmul(np.matmul(l.T[None], j), l[None])
        _, logdet = np.linalg.slogdet(m)
        gains[s:s + batch] = 0.5 * logdet
        post = np.matmul(np.matmul(l[None], np.linalg.inv(m)), l.T[None])
        stds[s:s + batch] = np.sqrt(np.einsum("bii->bi", post))
        seen_counts[s:s + batch] = vis.sum(axis=1)
    order = np.lexsort((np.arange(n), -gains))
    return gains[order], stds[order], seen_counts[order]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=1000)
    ap.add_argument("--views", type=int, default=10000)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    target = np.array([0.0, 0.0, 0.5])
    points, normals = box_points(args.points)
    dirs = fibonacci(args.views)
    eyes = target[None, :] + 0.8 * dirs
    r_wc = look_at(eyes, target)
    cov = np.diag([4e-4, 4e-4, 4e-4, 0.01, 0.01, 0.01])
    cam = (600.0, 600.0, 320.0, 240.0, 640.0, 480.0, 0.05)
    best = math.inf
    best_cpu = math.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        c0 = time.process_time()
        gains, _, seen = rank(points, normals, r_wc, eyes, target, cov, cam, 1.0, args.batch)
        best = min(best, time.perf_counter() - t0)
        # CPU time of the process (all threads): on a shared machine this
        # measures the code rather than the load.
        best_cpu = min(best_cpu, time.process_time() - c0)
    vp = args.points * args.views
    print("numpy %s: M=%d N=%d best of %d: wall %.3f s = %.1f ns per view-point, CPU %.1f ns per view-point"
          " (max gain %.4f nats, seen %d)"
          % (np.__version__, args.points, args.views, args.repeat, best, best / vp * 1e9,
             best_cpu / vp * 1e9, gains[0], seen[0]))


if __name__ == "__main__":
    main()
