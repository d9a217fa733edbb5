#!/usr/bin/env python3
"""Inputs for perf/scaling.sh (issue 17, point 4): generate configs, MVEE meshes, detections.

  scaling_inputs.py config KIND VALUE OUT.json   KIND: objects, resolution (WxH), samples,
                                                 views, estobjects
  scaling_inputs.py sphere N OUT.ply             UV sphere with about N vertices on the
                                                 ellipsoid of semi-axes 50, 30, 20 mm (rotated)
  scaling_inputs.py cloud N OUT.ply              N random points on that ellipsoid's surface,
                                                 with triangles (i, i+1, i+2) so assimp reads it
  scaling_inputs.py detections IN.json N OUT.json  N detections: IN's (oracle-noise) repeated and
                                                 jittered (centre and box +-2 px, axes +-3 %, score
                                                 random), fields score needs only

Only the Python standard library; deterministic (fixed seeds).
"""
import json
import math
import random
import struct
import sys


def cups_config(count, width=640, height=480, samples=2, views=10, scenes=1, name="scaling"):
    # The cups preset (table of cups, orbit, no visibility control), the table and the camera
    # distance scaled with sqrt(count) so that every cup fits on the table and in the image.
    scale = math.sqrt(max(count, 1) / 17.5)
    radius = max(120.0, 260.0 * scale)
    cam = 2.7 * radius
    return {
        "name": name, "split": "test", "seed": 1, "scenes": scenes,
        "image": {"width": width, "height": height, "hfov_deg": 55, "rgb_samples": samples},
        "objects": [{"model": "cup", "size_mm": 95, "count": count, "role": "target"}],
        "layout": {"kind": "table", "radius_mm": radius, "gap_mm": 3, "compact": True},
        "camera": {"trajectory": "orbit", "views": views, "radius_mm": [cam, cam * 1.15],
                   "elevation_deg": [28, 40],
                   "jitter": {"position_mm": 10, "elevation_deg": 2, "look_at_mm": 10,
                              "roll_deg": 1.5}},
        "visibility": {"mode": "none"},
        "background": {"kind": "pattern"},
    }


def config(kind, value):
    if kind == "objects":  # generate: objects per scene, 10 views at 640x480
        return cups_config(int(value))
    if kind == "resolution":  # generate: 16 cups, 10 views
        w, h = (int(v) for v in value.split("x"))
        return cups_config(16, width=w, height=h)
    if kind == "samples":  # generate: rgb_samples, 16 cups, 10 views at 640x480
        return cups_config(16, samples=int(value))
    if kind == "views":  # estimate: one scene of 16 cups seen in VALUE views, 160x120
        return cups_config(16, width=160, height=120, samples=1, views=int(value))
    if kind == "estobjects":  # estimate: VALUE cups, 10 per scene, 20 views each, 160x120
        n = int(value)
        return cups_config(10, width=160, height=120, samples=1, views=20, scenes=max(1, n // 10))
    raise SystemExit(f"unknown config kind {kind}")


ROT = None


def rotation():
    # A fixed rotation (x 30 deg, y 20 deg, z 50 deg) so the ellipsoid is not axis-aligned.
    global ROT
    if ROT is None:
        a, b, c = (math.radians(v) for v in (30, 20, 50))
        rx = [[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]]
        ry = [[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]]
        rz = [[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]]
        mul = lambda p, q: [[sum(p[i][k] * q[k][j] for k in range(3)) for j in range(3)]
                            for i in range(3)]
        ROT = mul(rz, mul(ry, rx))
    return ROT


def on_ellipsoid(u):
    r = rotation()
    p = (50.0 * u[0], 30.0 * u[1], 20.0 * u[2])
    return tuple(r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] + (10.0, -5.0, 3.0)[i]
                 for i in range(3))


def write_ply(path, verts, faces):
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\n"
                 "property float x\nproperty float y\nproperty float z\nelement face %d\n"
                 "property list uchar int vertex_indices\nend_header\n" %
                 (len(verts), len(faces))).encode())
        f.write(b"".join(struct.pack("<3f", *v) for v in verts))
        f.write(b"".join(struct.pack("<B3i", 3, *t) for t in faces))


def sphere(n):
    # rings x segments + 2 poles ~ n, segments = 2 rings
    rings = max(2, int(round(math.sqrt(n / 2.0))))
    segs = 2 * rings
    verts = [on_ellipsoid((0.0, 0.0, 1.0))]
    for i in range(1, rings + 1):
        th = math.pi * i / (rings + 1)
        for j in range(segs):
            ph = 2 * math.pi * j / segs
            verts.append(on_ellipsoid((math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph),
                                       math.cos(th))))
    verts.append(on_ellipsoid((0.0, 0.0, -1.0)))
    faces = []
    for j in range(segs):
        faces.append((0, 1 + j, 1 + (j + 1) % segs))
    for i in range(rings - 1):
        a, b = 1 + i * segs, 1 + (i + 1) * segs
        for j in range(segs):
            k = (j + 1) % segs
            faces.append((a + j, b + j, b + k))
            faces.append((a + j, b + k, a + k))
    last = len(verts) - 1
    base = 1 + (rings - 1) * segs
    for j in range(segs):
        faces.append((base + j, last, base + (j + 1) % segs))
    return verts, faces


def cloud(n):
    rng = random.Random(17)
    verts = []
    for _ in range(n):
        x, y, z = rng.gauss(0, 1), rng.gauss(0, 1), rng.gauss(0, 1)
        r = math.sqrt(x * x + y * y + z * z) or 1.0
        verts.append(on_ellipsoid((x / r, y / r, z / r)))
    faces = [(i, (i + 1) % n, (i + 2) % n) for i in range(0, n, 3)]
    return verts, faces


def detections(src, n, out):
    d = json.load(open(src))
    base = d["detections"]
    rng = random.Random(5)
    keep = ("im_id", "scene_id", "obj_id", "inst_id")
    dets = []
    for i in range(n):
        s = base[i % len(base)]
        e = s["ellipse"]
        bb = s["bbox"]
        if i < len(base):
            ell = e
        else:
            dx, dy = rng.uniform(-2, 2), rng.uniform(-2, 2)
            bb = [bb[0] + dx, bb[1] + dy, bb[2], bb[3]]
            ell = [e[0] + dx, e[1] + dy,
                   e[2] * rng.uniform(0.97, 1.03), e[3] * rng.uniform(0.97, 1.03),
                   e[4] + rng.uniform(-0.05, 0.05)]
        r = {k: s[k] for k in keep if k in s}
        r["ellipse"] = [round(v, 3) for v in ell]
        r["bbox"] = [round(v, 3) for v in bb]
        r["score"] = round(rng.random(), 6)
        dets.append(r)
    with open(out, "w") as f:
        f.write('{"format": "occbench-detections/1", "method": "%s", "dataset": "%s",\n'
                ' "params": {}, "detections": [\n' % (d["method"], d["dataset"]))
        f.write(",\n".join(json.dumps(r, separators=(",", ":")) for r in dets))
        f.write("\n]}\n")


def main(argv):
    if len(argv) < 2:
        raise SystemExit(__doc__)
    what = argv[1]
    if what == "config":
        json.dump(config(argv[2], argv[3]), open(argv[4], "w"), indent=1)
    elif what in ("sphere", "cloud"):
        v, f = (sphere if what == "sphere" else cloud)(int(argv[2]))
        write_ply(argv[3], v, f)
        print(len(v))
    elif what == "detections":
        detections(argv[2], int(argv[3]), argv[4])
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
