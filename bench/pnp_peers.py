#!/usr/bin/env python3
"""Python peers of `lambdatwist bench-pnp`, run in the bench's virtual environment.

Reads a PnP trial file (cpp/include/lambdatwist/eval/pnp_scenario.hpp: headerless little-endian
float64, 12 + 6 n per trial: R (9), t (3), pixels (2 n), points (3 n), inlier mask (n)), runs each
peer on every trial and writes its estimates in the core's estimate file format
(pnp_scoring.hpp: 14 + n float64 per trial: has_pose, R (9, row-major), t (3), ms per call, inlier
mask (n)), which the bench scores with the core's scorer. Prints one JSON object on stdout.

Every peer gets the same inlier threshold (4 px); the RANSAC loops of OpenCV get the same
confidence (0.9999) and iteration cap (10000) as lambdatwist's defaults; PoseLib runs with its
defaults (and with min_iterations = 0). The time of a call is measured around the call itself
(inputs prepared beforehand) and includes the Python binding.

Marker mode (a --serve command with "mode": "marker"): the square-marker trials of
cpp/include/lambdatwist/eval/marker_scenario.hpp (20 float64 per trial: R (9), t (3), corner
pixels (8)), solved by OpenCV's solvePnP on the four corners with the marker's object points in
IPPE_SQUARE order (the scenario's own order); results in the scenario's result layout (26
float64 per trial: pose count, R0 (9), t0 (3), R1 (9), t1 (3), microseconds per call).

Calibration mode (a --serve command with "mode": "calib"): bench/calib_peers.py's
cv2.calibrateCamera models on a calib-generate file of problems.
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


def marker_peer(kind, camera, size):
    """OpenCV on the four corners of a marker of side `size`: a function (corners 4x2) -> (poses, us)."""
    import cv2

    K = np.array([[camera[0], 0, camera[2]], [0, camera[1], camera[3]], [0, 0, 1.0]])
    dist = np.zeros(4)
    h = size / 2
    obj = np.array([[-h, h, 0], [h, h, 0], [h, -h, 0], [-h, -h, 0]], dtype=np.float64)
    flag = {"ippe-square": cv2.SOLVEPNP_IPPE_SQUARE, "sqpnp": cv2.SOLVEPNP_SQPNP, "iterative": cv2.SOLVEPNP_ITERATIVE}[kind]

    def run(x):
        t0 = time.perf_counter_ns()
        try:
            if kind == "ippe-square":  # both poses of the ambiguity, with their rms errors
                n, rvecs, tvecs, errors = cv2.solvePnPGeneric(obj, x, K, dist, flags=flag)
            else:
                ok, rvec, tvec = cv2.solvePnP(obj, x, K, dist, flags=flag)
                n, rvecs, tvecs, errors = (1, [rvec], [tvec], None) if ok else (0, [], [], None)
        except cv2.error:
            n = 0
        us = (time.perf_counter_ns() - t0) * 1e-3
        if not n:
            return [], us
        order = range(n) if errors is None else np.argsort(np.asarray(errors).ravel(), kind="stable")
        poses = [(cv2.Rodrigues(rvecs[i])[0], np.asarray(tvecs[i]).ravel()) for i in list(order)[:2]]
        return poses, us

    return run


MARKER_PEERS = {f"opencv-{k}": k for k in ("ippe-square", "sqpnp", "iterative")}


def run_marker_peers(input_path, camera, size, out_prefix, solvers, warmup, cache):
    """Runs each marker peer on every trial of the file; writes its results; returns the results."""
    data = np.fromfile(input_path, dtype="<f8")
    if data.size % 20:
        sys.exit(f"{input_path}: not a whole number of marker trials")
    corners = [np.ascontiguousarray(row[12:20].reshape(4, 2)) for row in data.reshape(-1, 20)]
    results = []
    for name in solvers:
        if name not in MARKER_PEERS:
            results.append({"name": name, "error": "unknown peer"})
            continue
        key = (name, "marker", tuple(camera), size)
        try:
            if key not in cache:
                cache[key] = marker_peer(MARKER_PEERS[name], camera, size)
                for x in corners[:warmup]:  # untimed, once per peer, camera and size
                    cache[key](x)
            run = cache[key]
        except Exception as e:  # noqa: BLE001
            results.append({"name": name, "error": f"{type(e).__name__}: {e}"})
            continue
        out = np.zeros((len(corners), 26))
        for k, x in enumerate(corners):
            poses, us = run(x)
            out[k, 0] = len(poses)
            for p, (R, t) in enumerate(poses):
                out[k, 1 + 12 * p:10 + 12 * p] = np.asarray(R).reshape(9)
                out[k, 10 + 12 * p:13 + 12 * p] = t
            out[k, 25] = us
        path = f"{out_prefix}.{name}.results"
        out.astype("<f8").tofile(path)
        results.append({"name": name, "trials": len(corners), "results": path})
    return results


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
    # "solvers"}, {"mode": "marker", "input", "camera", "size", "out_prefix", "solvers",
    # "warmup"} or {"mode": "calib", "input", "out_prefix", "solvers", "warmup"}), one JSON
    # result line back: the bench sends a round of trials at a time, so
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
            if cmd.get("mode") == "calib":
                from calib_peers import run_calib_peers

                peers = run_calib_peers(cmd["input"], cmd["out_prefix"], cmd["solvers"], int(cmd.get("warmup", 3)),
                                        cache.setdefault("calib", set()))
                print(json.dumps({"peers": peers}), flush=True)
                continue
            camera = [float(v) for v in cmd["camera"]]
            if cmd.get("mode") == "marker":
                peers = run_marker_peers(cmd["input"], camera, float(cmd["size"]), cmd["out_prefix"], cmd["solvers"],
                                         int(cmd.get("warmup", args.warmup)), cache)
            else:
                peers = run_peers(cmd["input"], int(cmd["points"]), camera, cmd["out_prefix"], cmd["solvers"], args.warmup, cache)
            print(json.dumps({"peers": peers}), flush=True)
        return
    camera = [float(v) for v in args.camera.split(",")]
    peers = run_peers(args.input, args.points, camera, args.out_prefix, args.solvers.split(","), args.warmup, cache)
    json.dump({"versions": versions(), "peers": peers}, sys.stdout)


if __name__ == "__main__":
    main()
