#!/usr/bin/env python3
"""Writes the cone meshes in bodies/ (deterministic: run it again and the files are identical).

    python3 tools/make_cone_mesh.py            # writes bodies/cone30_r0p1.stl and .obj

The cone is the body of cases/cone30_mesh_entry_3d.json: apex down at the origin, axis along
+y (up), deadrise beta = 30 degrees (half-angle 60), base radius R = 0.1 m, so its flat top is
at y = R tan(beta). The base circle is an inscribed regular polygon of N = 64 sides, so the mesh
has (N/(2 pi)) sin(2 pi/N) = 0.99839 of the cone's volume. Triangles wind counter-clockwise seen
from outside (outward normals), every edge is shared by two triangles: a closed solid, as
splashdown's mesh loader requires. Units: metres.
"""
import math
import os

BETA_DEG = 30.0
RADIUS = 0.1
SEGMENTS = 64


def cone(beta_deg, radius, n):
    """Vertices and outward-wound triangles: 0 = apex, 1 = centre of the top, 2.. = rim."""
    h = radius * math.tan(math.radians(beta_deg))
    verts = [(0.0, 0.0, 0.0), (0.0, h, 0.0)]
    for i in range(n):
        a = 2.0 * math.pi * i / n
        verts.append((radius * math.cos(a), h, radius * math.sin(a)))
    tris = []
    for i in range(n):
        p, q = 2 + i, 2 + (i + 1) % n
        tris.append((0, p, q))  # side: normal points out and down
        tris.append((1, q, p))  # top: normal points up
    return verts, tris


def normal(a, b, c):
    u = [b[k] - a[k] for k in range(3)]
    v = [c[k] - a[k] for k in range(3)]
    n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    s = math.sqrt(sum(x * x for x in n))
    return tuple(x / s for x in n)


def write_stl(path, name, verts, tris):
    with open(path, "w", newline="\n") as f:
        f.write(f"solid {name}\n")
        for t in tris:
            a, b, c = (verts[i] for i in t)
            f.write("  facet normal {:.9e} {:.9e} {:.9e}\n".format(*normal(a, b, c)))
            f.write("    outer loop\n")
            for p in (a, b, c):
                f.write("      vertex {:.9e} {:.9e} {:.9e}\n".format(*p))
            f.write("    endloop\n  endfacet\n")
        f.write(f"endsolid {name}\n")


def write_obj(path, name, verts, tris, tool="tools/make_cone_mesh.py", digits=12):
    """Wavefront OBJ of a triangle mesh (also used by tools/make_hull_mesh.py)."""
    v = "v {0:.{d}f} {1:.{d}f} {2:.{d}f}\n"
    with open(path, "w", newline="\n") as f:
        f.write(f"# {name}: written by {tool} (metres, outward winding)\n")
        f.write(f"o {name}\n")
        for p in verts:
            f.write(v.format(*p, d=digits))
        for t in tris:
            f.write("f {} {} {}\n".format(*(i + 1 for i in t)))


if __name__ == "__main__":
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bodies")
    os.makedirs(root, exist_ok=True)
    name = "cone30_r0p1"
    verts, tris = cone(BETA_DEG, RADIUS, SEGMENTS)
    write_stl(os.path.join(root, name + ".stl"), name, verts, tris)
    write_obj(os.path.join(root, name + ".obj"), name, verts, tris)
