#!/usr/bin/env python3
"""OpenCV's cv2.calibrateCamera on the calibration scenario's problems.

Reads a `lambdatwist-native calib-generate` file (docs/formats.md: per problem width, height, the
view count V, V point counts, 7 option values, every view's pixels, every view's points, the true
camera (9)) and writes, per problem, the estimate layout `lambdatwist-native calib-score` reads
(11 float64: ok, fx, fy, cx, cy, k1, k2, p1, p2, k3, ms per call). Models (--model):
  default   fx, fy, cx, cy, k1, k2, p1, p2, k3 (no flags)
  k1k2      square pixels, k1 k2 only (CALIB_FIX_ASPECT_RATIO | CALIB_ZERO_TANGENT_DIST | CALIB_FIX_K3)
  centre    and the principal point fixed at the centre (| CALIB_FIX_PRINCIPAL_POINT)
The initial camera is the identity (fx / fy = 1 for the fixed aspect ratio); OpenCV initialises the
intrinsics from the homographies itself. The time is measured around the call (inputs prepared
beforehand) and includes the Python binding. Usage: calib_peers.py --input F --output F --model M

`lambdatwist bench-calib` runs the same models through bench/pnp_peers.py --serve (its "calib"
mode calls run_calib_peers below), a round of problems at a time.
"""
import argparse
import time

import cv2
import numpy as np

FLAGS = {
    'default': 0,
    'k1k2': cv2.CALIB_FIX_ASPECT_RATIO | cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K3,
    'centre': cv2.CALIB_FIX_ASPECT_RATIO
    | cv2.CALIB_ZERO_TANGENT_DIST
    | cv2.CALIB_FIX_K3
    | cv2.CALIB_FIX_PRINCIPAL_POINT,
}


def problems(values):
    o = 0
    while o + 3 <= len(values):
        w, h, count = values[o], values[o + 1], int(values[o + 2])
        counts = [int(c) for c in values[o + 3 : o + 3 + count]]
        p = o + 3 + count + 7
        total = sum(counts)
        q = p + 2 * total
        views = []
        for n in counts:
            views.append((values[p : p + 2 * n].reshape(n, 1, 2), values[q : q + 3 * n].reshape(n, 1, 3)))
            p += 2 * n
            q += 3 * n
        yield int(w), int(h), views
        o = q + 9


def prepared(values):
    """Every problem's (width, height, object points, image points) as cv2.calibrateCamera takes them."""
    return [
        (w, h, [v[1].astype(np.float32) for v in views], [v[0].astype(np.float32) for v in views])
        for w, h, views in problems(values)
    ]


def calibrate(problem, model):
    """One call of cv2.calibrateCamera: the estimate row (11 values)."""
    w, h, object_points, image_points = problem
    K = np.eye(3)
    dist = np.zeros(5)
    t0 = time.perf_counter()
    try:
        _, K, dist, _, _ = cv2.calibrateCamera(object_points, image_points, (w, h), K, dist, flags=FLAGS[model])
        ok = 1.0
    except cv2.error:
        ok = 0.0
    ms = (time.perf_counter() - t0) * 1000
    d = np.zeros(5)
    d[: min(5, dist.size)] = np.ravel(dist)[:5]
    return [ok, K[0, 0], K[1, 1], K[0, 2], K[1, 2], d[0], d[1], d[2], d[3], d[4], ms]


# The bench's peer names: cv2.calibrateCamera with each model.
CALIB_PEERS = {f'opencv-{m}': m for m in FLAGS}


def run_calib_peers(input_path, out_prefix, solvers, warmup, warmed):
    """Each peer on every problem of the file (untimed calls first, once per peer); returns the results."""
    todo = prepared(np.fromfile(input_path, dtype='<f8'))
    results = []
    for name in solvers:
        if name not in CALIB_PEERS:
            results.append({'name': name, 'error': 'unknown peer'})
            continue
        model = CALIB_PEERS[name]
        if name not in warmed:
            for p in todo[:warmup]:
                calibrate(p, model)
            warmed.add(name)
        out = np.asarray([calibrate(p, model) for p in todo], dtype='<f8').reshape(-1, 11)
        path = f'{out_prefix}.{name}.estimates'
        out.tofile(path)
        results.append({'name': name, 'trials': len(todo), 'estimates': path})
    return results


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--input', required=True)
    ap.add_argument('--output', required=True)
    ap.add_argument('--model', choices=sorted(FLAGS), required=True)
    a = ap.parse_args()
    out = [calibrate(p, a.model) for p in prepared(np.fromfile(a.input, dtype='<f8'))]
    np.asarray(out, dtype='<f8').tofile(a.output)


if __name__ == '__main__':
    main()
