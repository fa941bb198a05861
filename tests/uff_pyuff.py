#!/usr/bin/env python3
"""Cross-check of modescope's UFF reader and writer against pyuff.

    uff_pyuff.py check DIR   read the files modescope wrote into DIR with pyuff
                             and compare with DIR/expected.json (modescope's numbers)
    uff_pyuff.py write DIR   write UFF files with pyuff into DIR, and
                             DIR/expected.json with the numbers modescope must read (SI)

Exits non-zero on any mismatch. Driven by scripts/pyuff_crosscheck.sh.
"""
import json
import math
import os
import sys

import numpy as np
import pyuff

REL = 1e-9
failures = []


def close(a, b, rel=REL):
    a, b = float(a), float(b)
    return a == b or abs(a - b) <= rel * max(abs(a), abs(b)) + 1e-300


def check_list(what, got, want, rel=REL):
    got = [float(v) for v in np.ravel(got)]
    want = [float(v) for v in want]
    if len(got) != len(want):
        failures.append(f"{what}: {len(got)} values, expected {len(want)}")
        return
    for i, (g, w) in enumerate(zip(got, want)):
        if not close(g, w, rel):
            failures.append(f"{what}[{i}]: pyuff {g!r}, modescope {w!r}")
            return


def check(directory):
    with open(os.path.join(directory, "expected.json")) as fh:
        expected = json.load(fh)
    for entry in expected["files"]:
        name = entry["name"]
        sets = pyuff.UFF(os.path.join(directory, name)).read_sets()
        if isinstance(sets, dict):
            sets = [sets]
        types = [int(s["type"]) for s in sets]
        want_types = [d["type"] for d in entry["datasets"]]
        if types != want_types:
            failures.append(f"{name}: pyuff sees datasets {types}, modescope wrote {want_types}")
            continue
        for k, (s, d) in enumerate(zip(sets, entry["datasets"])):
            w = f"{name} #{k} ({d['type']})"
            t = d["type"]
            if t == 151:
                if s["model_name"].strip() != d["model_name"].strip():
                    failures.append(f"{w}: model name {s['model_name']!r}")
            elif t == 164:
                check_list(w + " factors", [s["length"], s["force"], s["temp"], s["temp_offset"]], d["factors"])
                if int(s["units_code"]) != d["units_code"]:
                    failures.append(f"{w}: units code {s['units_code']}")
            elif t == 2420:
                check_list(w + " labels", s["CS_sys_labels"], d["labels"])
                check_list(w + " matrices", np.ravel(s["CS_matrices"]), d["matrices"])
            elif t in (15, 2411):
                check_list(w + " node_nums", s["node_nums"], d["node_nums"])
                check_list(w + " disp_cs", s["disp_cs"], d["disp_cs"])
                for ax in "xyz":
                    check_list(w + " " + ax, s[ax], d[ax])
            elif t == 82:
                if int(s["trace_num"]) != d["trace_num"]:
                    failures.append(f"{w}: trace number {s['trace_num']}")
                check_list(w + " nodes", s["nodes"], d["nodes"])
            elif t == 55:
                check_list(w + " node_nums", s["node_nums"], d["node_nums"])
                if d["analysis_type"] == 2:
                    check_list(w + " freq", [s["freq"]], [d["freq"]])
                else:
                    check_list(w + " eig", [s["eig"].real, s["eig"].imag], d["eig"])
                for j in range(d["dof"]):
                    r = np.asarray(s[f"r{j + 1}"])
                    check_list(f"{w} r{j + 1}.re", r.real, [v[j] for v in d["re"]])
                    if d["im"] is not None:
                        check_list(f"{w} r{j + 1}.im", r.imag, [v[j] for v in d["im"]])
            elif t == 58:
                for key in ("func_type", "rsp_node", "rsp_dir", "ref_node", "ref_dir"):
                    if int(s[key]) != d[key]:
                        failures.append(f"{w}: {key} pyuff {s[key]}, modescope {d[key]}")
                check_list(w + " x", s["x"], d["x"], 1e-6)
                data = np.asarray(s["data"])
                check_list(w + " re", data.real, d["re"])
                if d["im"] is not None:
                    check_list(w + " im", data.imag, d["im"])
    print(f"pyuff read {len(expected['files'])} modescope files")


def write(directory):
    os.makedirs(directory, exist_ok=True)
    files = []
    rng = np.random.default_rng(7)

    # File 1: SI geometry, modes and functions.
    name = "pyuff_si.uff"
    path = os.path.join(directory, name)
    if os.path.exists(path):
        os.remove(path)
    node_nums = np.array([1, 2, 3, 4])
    xyz = np.array([[0.0, 0.0, 0.0], [1.25, 0.0, 0.0], [1.25, 0.5, 0.0], [0.0, 0.5, -0.75]])
    sets = [
        {"type": 151, "model_name": "pyuff model", "description": "cross-check", "db_app": "pyuff",
         "program": "pyuff"},
        {"type": 164, "units_code": 1, "units_description": "SI", "temp_mode": 1,
         "length": 1.0, "force": 1.0, "temp": 1.0, "temp_offset": 273.15},
        {"type": 15, "node_nums": node_nums, "def_cs": np.zeros(4, int), "disp_cs": np.zeros(4, int),
         "color": np.ones(4, int), "x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2]},
        {"type": 82, "trace_num": 1, "n_nodes": 5, "color": 2, "id": "outline",
         "nodes": np.array([1, 2, 3, 4, 1])},
    ]
    shape3 = np.round(rng.normal(size=(4, 3)), 4)
    shape6 = np.round(rng.normal(size=(4, 6)), 4)
    shapec = np.round(rng.normal(size=(4, 3)), 4) + 1j * np.round(rng.normal(size=(4, 3)), 4)
    m = {"type": 55, "analysis_type": 2, "data_ch": 2, "spec_data_type": 8, "load_case": 1, "mode_n": 1,
         "freq": 12.5, "modal_m": 0.0, "modal_damp_vis": 0.0, "modal_damp_his": 0.0,
         "node_nums": node_nums, "id1": "mode 1"}
    for j in range(3):
        m[f"r{j + 1}"] = shape3[:, j]
    sets.append(m)
    m6 = dict(m, freq=40.0, mode_n=2, data_ch=3, id1="mode 2")
    for j in range(6):
        m6[f"r{j + 1}"] = shape6[:, j]
    sets.append(m6)
    lam = -2.0 + 1j * 2 * math.pi * 55.0
    lam = float("%.5e" % lam.real) + 1j * float("%.5e" % lam.imag)  # as pyuff prints it
    mc = {"type": 55, "analysis_type": 3, "data_ch": 2, "spec_data_type": 8, "load_case": 1, "mode_n": 3,
          "eig": lam, "modal_a": 0j, "modal_b": 0j, "node_nums": node_nums, "id1": "mode 3"}
    for j in range(3):
        mc[f"r{j + 1}"] = shapec[:, j]
    sets.append(mc)
    freq = np.arange(0.0, 20.0, 0.5)
    frf = rng.normal(size=freq.size) + 1j * rng.normal(size=freq.size)
    sets.append({"type": 58, "binary": 0, "func_type": 4, "rsp_node": 2, "rsp_dir": 3, "ref_node": 1,
                 "ref_dir": -3, "data": frf, "x": freq, "abscissa_spacing": 1, "abscissa_spec_data_type": 18,
                 "ordinate_spec_data_type": 12, "orddenom_spec_data_type": 13, "id1": "FRF 2+Z/1-Z"})
    t = np.arange(64) * 1e-3
    sig = np.sin(2 * math.pi * 50 * t)
    sets.append({"type": 58, "binary": 1, "func_type": 1, "rsp_node": 3, "rsp_dir": 1, "ref_node": 0,
                 "ref_dir": 0, "data": sig, "x": t, "abscissa_spacing": 1, "abscissa_spec_data_type": 17,
                 "ordinate_spec_data_type": 12, "orddenom_spec_data_type": 0, "id1": "time 3+X"})
    xu = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    coh = np.array([0.5, 0.75, 0.875, 0.9375, 0.96875])
    sets.append({"type": 58, "binary": 0, "func_type": 6, "rsp_node": 4, "rsp_dir": 2, "ref_node": 1,
                 "ref_dir": 2, "data": coh, "x": xu, "abscissa_spacing": 0, "abscissa_spec_data_type": 18, "orddenom_spec_data_type": 0,
                 "id1": "coherence"})
    pyuff.UFF(path).write_sets(sets, mode="overwrite")
    files.append({
        "name": name, "length_factor": 1.0,
        "nodes": {str(n): list(p) for n, p in zip(node_nums.tolist(), xyz.tolist())},
        "traces": [{"id": 1, "nodes": [1, 2, 3, 4, 1]}],
        "modes": [
            {"freq": 12.5, "dof": 3, "re": shape3.tolist(), "im": None},
            {"freq": 40.0, "dof": 6, "re": shape6.tolist(), "im": None},
            {"freq": abs(lam) / (2 * math.pi), "dof": 3, "re": shapec.real.tolist(), "im": shapec.imag.tolist()},
        ],
        "functions": [
            {"func_type": 4, "rsp": [2, 3], "ref": [1, -3], "x": freq.tolist(), "re": frf.real.tolist(),
             "im": frf.imag.tolist()},
            {"func_type": 1, "rsp": [3, 1], "ref": [0, 0], "x": t.tolist(), "re": sig.tolist(), "im": None},
            {"func_type": 6, "rsp": [4, 2], "ref": [1, 2], "x": xu.tolist(), "re": coh.tolist(), "im": None},
        ],
    })

    # File 2: millimetres (units code 5): modescope must convert to metres.
    name = "pyuff_mm.uff"
    path = os.path.join(directory, name)
    if os.path.exists(path):
        os.remove(path)
    mm = np.array([[10.0, 20.0, 30.0], [-100.5, 0.25, 1000.0]])
    shape_mm = np.array([[1.0, -2.0, 0.5], [0.25, 4.0, -8.0]])
    sets = [
        {"type": 164, "units_code": 5, "units_description": "mm (milli-newton)", "temp_mode": 2,
         "length": 1000.0, "force": 1000.0, "temp": 1.0, "temp_offset": 273.15},
        {"type": 15, "node_nums": np.array([10, 20]), "def_cs": np.zeros(2, int), "disp_cs": np.zeros(2, int),
         "color": np.zeros(2, int), "x": mm[:, 0], "y": mm[:, 1], "z": mm[:, 2]},
        dict({"type": 55, "analysis_type": 2, "data_ch": 2, "spec_data_type": 8, "load_case": 1, "mode_n": 1,
              "freq": 100.0, "modal_m": 0.0, "modal_damp_vis": 0.01, "modal_damp_his": 0.0,
              "node_nums": np.array([10, 20])},
             **{f"r{j + 1}": shape_mm[:, j] for j in range(3)}),
    ]
    pyuff.UFF(path).write_sets(sets, mode="overwrite")
    files.append({
        "name": name, "length_factor": 1000.0,
        "nodes": {"10": (mm[0] / 1000).tolist(), "20": (mm[1] / 1000).tolist()},
        "traces": [],
        "modes": [{"freq": 100.0, "dof": 3, "re": (shape_mm / 1000).tolist(), "im": None}],
        "functions": [],
    })
    with open(os.path.join(directory, "expected.json"), "w") as fh:
        json.dump({"files": files}, fh)
    print(f"pyuff wrote {len(files)} files into {directory}")


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("check", "write"):
        print(__doc__)
        sys.exit(2)
    (check if sys.argv[1] == "check" else write)(sys.argv[2])
    if failures:
        print(f"{len(failures)} mismatch(es):")
        for f in failures[:50]:
            print("  " + f)
        sys.exit(1)
