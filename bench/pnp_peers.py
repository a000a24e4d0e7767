#!/usr/bin/env python3
"""Python peers of `lambdatwist bench-pnp` (issue 7), run in the bench's virtual environment.

Reads a PnP trial file (cpp/include/lambdatwist/eval/pnp_scenario.hpp: headerless little-endian
float64, 12 + 6 n per trial: R (9), t (3), pixels (2 n), points (3 n), inlier mask (n)), runs each
peer on every trial and writes its estimates in the core's estimate file format
(pnp_scoring.hpp: 14 + n float64 per trial: has_pose, R (9, row-major), t (3), ms per call, inlier
mask (n)), which the bench scores with the core's scorer. Prints one JSON object on stdout.

Every peer gets the same inlier threshold (4 px); the RANSAC loops of OpenCV get the same
confidence (0.9999) and iteration cap (10000) as lambdatwist's defaults; PoseLib runs with its
defaults (and with min_iterations = 0). The time of a call is measured around the call itself
(inputs prepared beforehand) and includes the Python binding.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peers import versions  # noqa: E402  (the P3P peers' report of the same packages)

THRESHOLD = 4.0
CONFIDENCE = 0.9999
MAX_ITERATIONS = 10000


def load(path, n):
    data = np.fromfile(path, dtype="<f8")
    per = 12 + 6 * n
    if data.size % per:
        sys.exit(f"{path}: not a whole number of {n}-point trials")
    data = data.reshape(-1, per)
    pixels = data[:, 12:12 + 2 * n].reshape(-1, n, 2)
    points = data[:, 12 + 2 * n:12 + 5 * n].reshape(-1, n, 3)
    return [(np.ascontiguousarray(pixels[k]), np.ascontiguousarray(points[k])) for k in range(len(data))]


def opencv_peer(kind, camera):
    import cv2

    K = np.array([[camera[0], 0, camera[2]], [0, camera[1], camera[3]], [0, 0, 1.0]])
    dist = np.zeros(4)
    if kind == "usac":
        params = cv2.UsacParams()
        params.threshold = THRESHOLD
        params.confidence = CONFIDENCE
        params.maxIterations = MAX_ITERATIONS

        def call(x, X):
            ok, _, rvec, tvec, inliers = cv2.solvePnPRansac(X, x, K, dist, params=params)
            return ok, rvec, tvec, inliers
    else:
        flag = {"ap3p": cv2.SOLVEPNP_AP3P, "sqpnp": cv2.SOLVEPNP_SQPNP}[kind]

        def call(x, X):
            return cv2.solvePnPRansac(X, x, K, dist, iterationsCount=MAX_ITERATIONS, reprojectionError=THRESHOLD,
                                      confidence=CONFIDENCE, flags=flag)

    def run(x, X):
        t0 = time.perf_counter_ns()
        try:
            ok, rvec, tvec, inliers = call(x, X)
        except cv2.error:
            ok = False
        ms = (time.perf_counter_ns() - t0) * 1e-6
        if not ok or rvec is None or tvec is None:
            return None, ms, None
        mask = np.zeros(len(x))
        if inliers is not None:
            mask[np.asarray(inliers).ravel()] = 1
        return (cv2.Rodrigues(rvec)[0], np.asarray(tvec).ravel()), ms, mask

    return run


def poselib_peer(min_iterations, camera):
    import poselib

    cam = {"model": "PINHOLE", "width": int(camera[4]), "height": int(camera[5]), "params": list(camera[:4])}
    ransac = {"max_reproj_error": THRESHOLD}
    if min_iterations is not None:
        ransac["min_iterations"] = min_iterations

    def run(x, X):
        t0 = time.perf_counter_ns()
        pose, info = poselib.estimate_absolute_pose(x, X, cam, ransac, {})
        ms = (time.perf_counter_ns() - t0) * 1e-6
        if info.get("num_inliers", 0) < 4:  # PoseLib returns an identity pose when it finds nothing
            return None, ms, None
        return (pose.R, pose.t), ms, np.asarray(info["inliers"], dtype=float)

    return run


PEERS = {
    "opencv-ap3p": lambda cam: opencv_peer("ap3p", cam),
    "opencv-sqpnp": lambda cam: opencv_peer("sqpnp", cam),
    "opencv-usac": lambda cam: opencv_peer("usac", cam),
    "poselib": lambda cam: poselib_peer(None, cam),
    "poselib-min0": lambda cam: poselib_peer(0, cam),
}


def run_peers(input_path, n, camera, out_prefix, solvers, warmup, cache):
    """Runs each peer on every trial of the file; writes its estimates; returns the results."""
    trials = load(input_path, n)
    results = []
    for name in solvers:
        if name not in PEERS:
            results.append({"name": name, "error": "unknown peer"})
            continue
        key = (name, tuple(camera))
        try:
            if key not in cache:
                cache[key] = PEERS[name](camera)
                for x, X in trials[:warmup]:  # untimed, once per peer and camera
                    cache[key](x, X)
            run = cache[key]
        except Exception as e:  # noqa: BLE001
            results.append({"name": name, "error": f"{type(e).__name__}: {e}"})
            continue
        out = np.zeros((len(trials), 14 + n))
        for k, (x, X) in enumerate(trials):
            pose, ms, mask = run(x, X)
            out[k, 13] = ms
            if pose is not None:
                out[k, 0] = 1
                out[k, 1:10] = np.asarray(pose[0]).reshape(9)
                out[k, 10:13] = np.asarray(pose[1]).reshape(3)
                if mask is not None:
                    out[k, 14:] = mask
        path = f"{out_prefix}.{name}.estimates"
        out.astype("<f8").tofile(path)
        results.append({"name": name, "trials": len(trials), "estimates": path})
    return results


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--input", help="trial file")
    ap.add_argument("--points", type=int, help="points per trial")
    ap.add_argument("--camera", help="fx,fy,cx,cy,width,height")
    ap.add_argument("--out-prefix")
    ap.add_argument("--solvers", default=",".join(PEERS))
    ap.add_argument("--warmup", type=int, default=3, help="untimed calls before the timed ones")
    # --serve: one JSON command per stdin line ({"input", "points", "camera", "out_prefix",
    # "solvers"}), one JSON result line back: the bench sends a round of trials at a time, so
    # that these peers' calls interleave with its other rows'.
    ap.add_argument("--serve", action="store_true")
    args = ap.parse_args()

    cache = {}
    if args.serve:
        print(json.dumps({"versions": versions()}), flush=True)
        for line in sys.stdin:
            if not line.strip():
                break
            cmd = json.loads(line)
            camera = [float(v) for v in cmd["camera"]]
            peers = run_peers(cmd["input"], int(cmd["points"]), camera, cmd["out_prefix"], cmd["solvers"], args.warmup, cache)
            print(json.dumps({"peers": peers}), flush=True)
        return
    camera = [float(v) for v in args.camera.split(",")]
    peers = run_peers(args.input, args.points, camera, args.out_prefix, args.solvers.split(","), args.warmup, cache)
    json.dump({"versions": versions(), "peers": peers}, sys.stdout)


if __name__ == "__main__":
    main()
