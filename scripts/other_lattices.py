#!/usr/bin/env python3
"""10 000-body lattices written another way than `large_models lattice`,
for timing the sparse solver on models it was not tuned on.

  python3 scripts/other_lattices.py KIND OUT.json [N]

An N x N grid (100 unless given) of 20 kg plates 0.45 x 0.45 x 0.05 m at a
0.5 m pitch, neighbours joined at the midpoint between them by a diagonal
6 x 6 link (5e7 N/m, 5e4 N·m/rad). KIND says what holds the grid:
  all       a 6 x 6 mount (1e6, 1e6, 2e6 N/m; 2e3, 2e3, 1e3 N·m/rad) under every body;
  edge      the same mounts under the bodies of the rim only (a plate held at its edge);
  edgerand  as edge, each mass off by up to ±10 % (seeded, so the file is always the same);
  trans     as edge, each link four springs of three translations (5e6 N/m) at offset points.
Standard library only.
"""
import json
import random
import sys


def lattice(kind, n=100, pitch=0.5):
    rng = random.Random(1)
    bodies, connections = [], []

    def name(i, j):
        return f"b{i}_{j}"

    for i in range(n):
        for j in range(n):
            scale = 1 + rng.uniform(-0.1, 0.1) if kind == "edgerand" else 1.0
            m = 20.0 * scale
            a, b, c = 0.45, 0.45, 0.05
            inertia = [m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12]
            x, y = i * pitch, j * pitch
            bodies.append({
                "name": name(i, j), "mass": m, "com": [x, y, 0.1], "inertia": inertia,
                "surfaces": [{"center": [x, y, 0.125], "half_u": [0.225, 0, 0], "half_v": [0, 0.225, 0]}],
            })
            rim = i in (0, n - 1) or j in (0, n - 1)
            if kind == "all" or rim:
                connections.append({
                    "name": f"m{i}_{j}", "bodies": [name(i, j), "ground"], "point": [x, y, 0.0],
                    "role": "mount", "stiffness": {"diagonal": [1e6, 1e6, 2e6, 2e3, 2e3, 1e3]},
                })
            for di, dj in ((1, 0), (0, 1)):
                if i + di >= n or j + dj >= n:
                    continue
                px, py = x + di * pitch / 2, y + dj * pitch / 2
                other = name(i + di, j + dj)
                if kind == "trans":
                    for k, off in enumerate((-0.1, 0.1)):
                        for z in (0.05, 0.15):
                            p = [px + (off if dj else 0), py + (off if di else 0), z]
                            connections.append({
                                "name": f"l{i}_{j}_{di}{k}{z}", "bodies": [name(i, j), other],
                                "point": p, "stiffness": {"diagonal": [5e6, 5e6, 5e6]},
                            })
                else:
                    connections.append({
                        "name": f"l{i}_{j}_{di}", "bodies": [name(i, j), other],
                        "point": [px, py, 0.1],
                        "stiffness": {"diagonal": [5e7, 5e7, 5e7, 5e4, 5e4, 5e4]},
                    })
    return {"format": "modescope-model/1", "name": f"{n} x {n} lattice, {kind}",
            "bodies": bodies, "connections": connections}


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4) or sys.argv[1] not in ("all", "edge", "edgerand", "trans"):
        sys.exit(__doc__)
    size = int(sys.argv[3]) if len(sys.argv) == 4 else 100
    with open(sys.argv[2], "w") as out:
        json.dump(lattice(sys.argv[1], size), out)
