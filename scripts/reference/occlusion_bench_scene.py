"""The occlusion bench scene of docs/performance.md: a 10 000-view, 1000-point scene with its
model replaced by a 5000-triangle torus (major radius 5 cm, minor 2 cm, 50 x 50 grid),
sampled evenly (1000 points, seed 1) and self-occluding (scene format 2).

    python3 scripts/reference/occlusion_bench_scene.py SCENE.json OUT_DIR

SCENE.json is `nbv generate --views 10000 --points 1000` (any version-1 scene works); OUT_DIR
receives torus.obj and scene-occ.json.
"""
import json, math, os, sys
# 5000-triangle torus (50 x 50 grid, 2 triangles per cell), metres, outward windings
R, r, n, m = 0.05, 0.02, 50, 50
with open(os.path.join(sys.argv[2], 'torus.obj'), 'w') as f:
    for i in range(n):
        u = 2 * math.pi * i / n
        for j in range(m):
            v = 2 * math.pi * j / m
            x = (R + r * math.cos(v)) * math.cos(u)
            y = (R + r * math.cos(v)) * math.sin(u)
            z = r * math.sin(v)
            f.write(f"v {x:.9f} {y:.9f} {z:.9f}\n")
    idx = lambda i, j: (i % n) * m + (j % m) + 1
    for i in range(n):
        for j in range(m):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            f.write(f"f {a} {b} {c}\nf {a} {c} {d}\n")
src = json.load(open(sys.argv[1]))
src['version'] = 2
obj = src['object']
obj.pop('points', None); obj.pop('normals', None)
obj['mesh'] = {'path': 'torus.obj', 'unit': 'm'}
obj['sample'] = {'count': 1000, 'seed': 1, 'method': 'even'}
json.dump(src, open(os.path.join(sys.argv[2], 'scene-occ.json'), 'w'))
