#!/usr/bin/env python3
"""Writes bodies/flare_hull.obj, a non-convex 3D hull (deterministic: run it again and the file
is identical).

    python3 tools/make_hull_mesh.py            # writes bodies/flare_hull.obj

The hull of cases/hard/hull_mesh_entry_3d.json: a bow-flare section, keel at the origin, y up,
extruded along z over 0.2 m (z from -0.1 to 0.1) and narrowed towards the bow (z > 0).

- Section (half, x >= 0; mirrored about x = 0): keel (0, 0), then (0.03, 0.03), (0.06, 0.05),
  (0.1, 0.06), the deck edge (0.1, 0.09). The faces rise at 45, 33.7 and 14 degrees of deadrise:
  the outline turns right at (0.03, 0.03) and (0.06, 0.05), two concave corners per side,
  so the hull is not convex.
- Stations: 21, equally spaced in z. At station z the breadth (x) is scaled by
  s(z) = 1 for z <= 0 and 1 - 0.6 (z / 0.1)^2 for z > 0 (0.4 at the bow end); heights are kept,
  so the faces steepen towards the bow.
- Triangles: two per edge between neighbouring stations, the end sections ear-clipped. They wind
  counter-clockwise seen from outside (outward normals), every edge is shared by two triangles:
  a closed solid, as splashdown's mesh loader requires. Units: metres.
"""
import os

from make_cone_mesh import write_obj

HALF_SECTION = [(0.0, 0.0), (0.03, 0.03), (0.06, 0.05), (0.1, 0.06), (0.1, 0.09)]
LENGTH = 0.2
STATIONS = 21


def section():
    """The full section, counter-clockwise (interior on the left), from the keel."""
    right = HALF_SECTION
    left = [(-x, y) for x, y in reversed(HALF_SECTION[1:])]
    return right + left


def breadth_scale(z):
    half = 0.5 * LENGTH
    return 1.0 if z <= 0.0 else 1.0 - 0.6 * (z / half) ** 2


def orient(a, b, c):
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def ear_clip(pts):
    """Counter-clockwise triangles covering a simple counter-clockwise polygon."""
    idx = list(range(len(pts)))
    tris = []
    while len(idx) > 3:
        m = len(idx)
        for k in range(m):
            a, b, c = idx[k - 1], idx[k], idx[(k + 1) % m]
            if orient(pts[a], pts[b], pts[c]) <= 0.0:
                continue
            inside = any(
                q not in (a, b, c)
                and orient(pts[a], pts[b], pts[q]) >= 0.0
                and orient(pts[b], pts[c], pts[q]) >= 0.0
                and orient(pts[c], pts[a], pts[q]) >= 0.0
                for q in idx
            )
            if not inside:
                tris.append((a, b, c))
                del idx[k]
                break
        else:
            raise ValueError("no ear found: the section is not simple")
    tris.append(tuple(idx))
    return tris


def hull():
    sec = section()
    n = len(sec)
    verts = []
    for s in range(STATIONS):
        z = -0.5 * LENGTH + LENGTH * s / (STATIONS - 1)
        k = breadth_scale(z)
        verts.extend((k * x, y, z) for x, y in sec)
    tris = []
    for s in range(STATIONS - 1):
        for i in range(n):
            j = (i + 1) % n
            a, b = s * n + i, s * n + j
            c, d = (s + 1) * n + j, (s + 1) * n + i
            tris.append((a, b, c))
            tris.append((a, c, d))
    cap = ear_clip(sec)
    last = (STATIONS - 1) * n
    for a, b, c in cap:
        tris.append((last + a, last + b, last + c))  # bow end, normal +z
        tris.append((c, b, a))  # stern end, normal -z
    return verts, tris


def volume(verts, tris):
    v = 0.0
    for t in tris:
        a, b, c = (verts[i] for i in t)
        v += (
            a[0] * (b[1] * c[2] - b[2] * c[1])
            - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0])
        ) / 6.0
    return v


def main():
    verts, tris = hull()
    v = volume(verts, tris)
    assert v > 0.0, "triangles must wind outward"
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bodies")
    path = os.path.normpath(os.path.join(out, "flare_hull.obj"))
    write_obj(path, "flare_hull", verts, tris, tool="tools/make_hull_mesh.py", digits=9)
    print(f"{path}: {len(verts)} vertices, {len(tris)} triangles, volume {v:.6e} m^3")


if __name__ == "__main__":
    main()
