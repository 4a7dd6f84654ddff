#!/usr/bin/env python3
"""Writes the PLY fixtures of the mesh crate's reader tests with Python's `plyfile`
(an independent PLY writer: `pip install plyfile`, tested with plyfile 1.1.5, numpy 2.4).

The geometry is a closed box 40 x 20 x 10 mm with its lowest corner at (10, 20, 30) mm:
vertices 0-3 at z = 30, 4-7 at z = 40, in the order (x, y) = (10, 20), (50, 20),
(50, 40), (10, 40). Six quad faces (fan-triangulated by the reader into 12 triangles)
plus one degenerate triangle (a repeated index, dropped and counted). Hand-worked in
metres: vertex 0 = (0.010, 0.020, 0.030), vertex 6 = (0.050, 0.040, 0.040),
volume 8000 mm^3 = 8e-6 m^3, area 2800 mm^2 = 2.8e-3 m^2.

Vertex normals are written pointing INWARD (the corner's (+-1, +-1, +-1)/sqrt(3)
negated), so that a test can check that sampling does not trust their stored sign.
Faces are written with mixed windings, so that a test can check outward orientation.
Extra properties (a vertex colour, a face flag) and an extra element (`material`)
check that the reader reads past what it does not use.

Files (in crates/mesh/tests/fixtures/):
  box_mm_binary_le.ply   binary little endian, float32 x y z nx ny nz, uchar red,
                         list uchar int32 vertex_indices, int32 flags; then `material`
  box_mm_ascii.ply       ASCII, float64 x y z, list int32 int32 vertex_index
  box_m_binary_be.ply    binary big endian, float64 x y z in METRES, list uchar uint32
                         vertex_indices

Usage: mesh_ply_fixtures.py [output dir]   (default: crates/mesh/tests/fixtures)
"""

import os
import sys

import numpy as np
from plyfile import PlyData, PlyElement

CORNERS_XY = [(10.0, 20.0), (50.0, 20.0), (50.0, 40.0), (10.0, 40.0)]
Z_LEVELS = [30.0, 40.0]
CENTRE = (30.0, 30.0, 35.0)

# Windings deliberately mixed: two quads inward, four outward.
QUADS = [
    [0, 1, 2, 3],  # bottom z = 30, normal +z: inward
    [4, 5, 6, 7],  # top z = 40, normal +z: outward
    [0, 1, 5, 4],  # y = 20, normal -y: outward
    [1, 2, 6, 5],  # x = 50, normal +x: outward
    [3, 7, 6, 2],  # y = 40, normal +y: outward
    [0, 3, 7, 4],  # x = 10, normal +x: inward
]
DEGENERATE = [0, 5, 5]


def vertices_mm():
    return [(x, y, z) for z in Z_LEVELS for (x, y) in CORNERS_XY]


def inward_normals(vs):
    out = []
    for v in vs:
        d = [np.sign(CENTRE[i] - v[i]) for i in range(3)]
        n = np.sqrt(3.0)
        out.append((d[0] / n, d[1] / n, d[2] / n))
    return out


def faces():
    return QUADS + [DEGENERATE]


def write_binary_le(path):
    vs = vertices_mm()
    ns = inward_normals(vs)
    vertex = np.array(
        [(*v, *n, 200) for v, n in zip(vs, ns)],
        dtype=[("x", "f4"), ("y", "f4"), ("z", "f4"),
               ("nx", "f4"), ("ny", "f4"), ("nz", "f4"), ("red", "u1")],
    )
    face = np.empty(len(faces()), dtype=[("vertex_indices", "O"), ("flags", "i4")])
    for i, f in enumerate(faces()):
        face[i] = (np.array(f, dtype="i4"), 7)
    material = np.array([(0.5, 3), (0.25, 4)], dtype=[("shininess", "f4"), ("id", "i2")])
    PlyData(
        [
            PlyElement.describe(vertex, "vertex"),
            PlyElement.describe(face, "face", len_types={"vertex_indices": "u1"},
                                val_types={"vertex_indices": "i4"}),
            PlyElement.describe(material, "material"),
        ],
        text=False,
        byte_order="<",
        comments=["written by scripts/reference/mesh_ply_fixtures.py (plyfile)"],
    ).write(path)


def write_ascii(path):
    vertex = np.array(vertices_mm(), dtype=[("x", "f8"), ("y", "f8"), ("z", "f8")])
    face = np.empty(len(faces()), dtype=[("vertex_index", "O")])
    for i, f in enumerate(faces()):
        face[i] = (np.array(f, dtype="i4"),)
    PlyData(
        [
            PlyElement.describe(vertex, "vertex"),
            PlyElement.describe(face, "face", len_types={"vertex_index": "i4"},
                                val_types={"vertex_index": "i4"}),
        ],
        text=True,
        comments=["written by scripts/reference/mesh_ply_fixtures.py (plyfile)"],
    ).write(path)


def write_binary_be_metres(path):
    vertex = np.array([tuple(c / 1000.0 for c in v) for v in vertices_mm()],
                      dtype=[("x", "f8"), ("y", "f8"), ("z", "f8")])
    face = np.empty(len(faces()), dtype=[("vertex_indices", "O")])
    for i, f in enumerate(faces()):
        face[i] = (np.array(f, dtype="u4"),)
    PlyData(
        [
            PlyElement.describe(vertex, "vertex"),
            PlyElement.describe(face, "face", len_types={"vertex_indices": "u1"},
                                val_types={"vertex_indices": "u4"}),
        ],
        text=False,
        byte_order=">",
        comments=["written by scripts/reference/mesh_ply_fixtures.py (plyfile)"],
    ).write(path)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default = os.path.join(here, "..", "..", "crates", "mesh", "tests", "fixtures")
    out = sys.argv[1] if len(sys.argv) > 1 else default
    os.makedirs(out, exist_ok=True)
    write_binary_le(os.path.join(out, "box_mm_binary_le.ply"))
    write_ascii(os.path.join(out, "box_mm_ascii.ply"))
    write_binary_be_metres(os.path.join(out, "box_m_binary_be.ply"))


if __name__ == "__main__":
    main()
