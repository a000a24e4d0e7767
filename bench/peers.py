#!/usr/bin/env python3
"""Native P3P peers for `lambdatwist bench`, run in the virtual environment the bench creates.

Reads a lambdatwist dataset file (30 little-endian float64 per sample: y1 y2 y3, x1 x2 x3, R, t),
solves each sample with each peer, and writes per peer: the poses in lambdatwist's flat layout
(per sample 4 poses of 19 float64: R row-major, t, then q and centre left 0), the pose counts
(uint8) and the per-sample times (float64 ns). Prints one JSON object on stdout.

Timings include the Python binding (argument conversion, list building): these are the times a
Python user sees, not the C++ solvers' own.
"""
import argparse
import json
import sys
import time

import numpy as np


def load(path, limit):
    data = np.fromfile(path, dtype="<f8")
    if data.size % 30:
        sys.exit(f"{path}: not a multiple of 30 float64")
    data = data.reshape(-1, 30)
    if limit:
        data = data[:limit]
    y = data[:, 0:9].reshape(-1, 3, 3)
    x = data[:, 9:18].reshape(-1, 3, 3)
    return y, x


def opencv_solver(flag):
    import cv2

    K = np.eye(3)
    dist = np.zeros((4, 1))

    def prepare(y, x):
        image = np.ascontiguousarray(y[:, :2] / y[:, 2:3])  # normalised image coordinates
        return (np.ascontiguousarray(x), image)

    def solve(args):
        _, rvecs, tvecs = cv2.solveP3P(args[0], args[1], K, dist, flags=flag)
        # OpenCV returns rotation vectors; R comes from Rodrigues (as an OpenCV user gets it).
        return [(cv2.Rodrigues(r)[0], t.ravel()) for r, t in zip(rvecs, tvecs)]

    return prepare, solve


def poselib_solver():
    import poselib

    def prepare(y, x):
        return (np.ascontiguousarray(y), np.ascontiguousarray(x))

    def solve(args):
        return [(p.R, p.t) for p in poselib.p3p(args[0], args[1])]

    return prepare, solve


def versions():
    out = {"python": sys.version.split()[0], "numpy": np.__version__}
    try:
        import cv2
        out["opencv"] = cv2.__version__
    except Exception as e:  # noqa: BLE001
        out["opencv"] = f"unavailable: {e}"
    try:
        from importlib.metadata import version
        out["poselib"] = version("poselib")
    except Exception as e:  # noqa: BLE001
        out["poselib"] = f"unavailable: {e}"
    return out


def make_solver(name):
    if name == "opencv-ap3p":
        import cv2
        return opencv_solver(cv2.SOLVEPNP_AP3P)
    if name == "opencv-p3p":
        import cv2
        return opencv_solver(cv2.SOLVEPNP_P3P)
    if name == "poselib-p3p":
        return poselib_solver()
    raise ValueError("unknown peer")


def timed_pass(solve, inputs):
    """One timed pass over every sample, one timer around the loop; ns per solve."""
    t0 = time.perf_counter_ns()
    for args in inputs:
        solve(args)
    return (time.perf_counter_ns() - t0) / max(1, len(inputs))


def write_outputs(name, solve, inputs, prefix):
    """The pass that keeps the poses, with the per-sample times (Fig. 2b) of its first 20000 calls
    (the call alone: the poses are stored outside the timer)."""
    n = len(inputs)
    poses = np.zeros((n, 4, 19))
    counts = np.zeros(n, dtype=np.uint8)
    per_sample = np.zeros(min(n, 20000))
    for i in range(n):
        t0 = time.perf_counter_ns()
        sols = solve(inputs[i])
        if i < len(per_sample):
            per_sample[i] = time.perf_counter_ns() - t0
        c = min(len(sols), 4)
        counts[i] = c
        for j in range(c):
            R, t = sols[j]
            poses[i, j, 0:9] = np.asarray(R).reshape(9)
            poses[i, j, 9:12] = np.asarray(t).reshape(3)
    poses.astype("<f8").tofile(prefix + ".poses")
    counts.tofile(prefix + ".counts")
    per_sample.astype("<f8").tofile(prefix + ".times")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--input", required=True)
    ap.add_argument("--out-prefix", required=True)
    ap.add_argument("--solvers", default="opencv-ap3p,opencv-p3p,poselib-p3p")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--limit", type=int, default=0)
    # --serve: after loading, one timed pass of every solver per "pass" line on stdin (a JSON
    # line of ns per solve back), the outputs on "finish": so that the bench interleaves these
    # passes with its other rows' passes.
    ap.add_argument("--serve", action="store_true")
    args = ap.parse_args()

    y, x = load(args.input, args.limit)
    n = len(y)
    results = []
    ready = []
    for name in args.solvers.split(","):
        try:
            prepare, solve = make_solver(name)
        except Exception as e:  # noqa: BLE001
            results.append({"name": name, "error": f"{type(e).__name__}: {e}"})
            continue
        inputs = [prepare(y[i], x[i]) for i in range(n)]
        entry = {"name": name, "samples": n, "pass_ns": [], "prefix": f"{args.out_prefix}.{name}"}
        results.append(entry)
        ready.append((entry, solve, inputs))
    if args.serve:
        print(json.dumps({"ready": [e["name"] for e, _, _ in ready]}), flush=True)
        for line in sys.stdin:
            if line.strip() != "pass":
                break
            ns = {}
            for entry, solve, inputs in ready:
                ns[entry["name"]] = timed_pass(solve, inputs)
                entry["pass_ns"].append(ns[entry["name"]])
            print(json.dumps({"pass_ns": ns}), flush=True)
    else:
        for _ in range(max(1, args.repeat)):
            for entry, solve, inputs in ready:
                entry["pass_ns"].append(timed_pass(solve, inputs))
    for entry, solve, inputs in ready:
        write_outputs(entry["name"], solve, inputs, entry["prefix"])
    print(json.dumps({"versions": versions(), "peers": results}), flush=True)


if __name__ == "__main__":
    main()
