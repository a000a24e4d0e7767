// Test helper (not installed): the core's camera model on the command line, for
// tests/node/distortion.test.ts, which checks it against its own Brown-Conrady written from
// OpenCV's formula. Little-endian float64 on stdin and stdout:
//   camera_probe distort    < fx fy cx cy k1 k2 p1 p2 k3, then (x, y) ...    > (xd, yd) ...
//   camera_probe undistort  < camera, then (xd, yd) ...                      > (ok, x, y) ...
//   camera_probe project    < camera, R (9, row-major), t (3), then X (3) ... > (ok, u, v) ...
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "lambdatwist/robust_pose.hpp"

using namespace lambdatwist;

namespace {

bool read(double* v, std::size_t n) { return std::fread(v, sizeof(double), n, stdin) == n; }
void write(std::initializer_list<double> v) {
    for (double x : v) std::fwrite(&x, sizeof x, 1, stdout);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: camera_probe distort|undistort|project < input > output\n");
        return 2;
    }
    const std::string mode = argv[1];
    double c[9];
    if (!read(c, 9)) return 2;
    const Camera cam{c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8]};
    if (mode == "distort") {
        double p[2];
        while (read(p, 2)) {
            double xd, yd;
            distort(cam, p[0], p[1], &xd, &yd);
            write({xd, yd});
        }
    } else if (mode == "undistort") {
        double p[2];
        while (read(p, 2)) {
            double x = 0, y = 0;
            const bool ok = undistort(cam, p[0], p[1], &x, &y);
            write({ok ? 1.0 : 0.0, x, y});
        }
    } else if (mode == "project") {
        double rt[12];
        if (!read(rt, 12)) return 2;
        CameraPose pose;
        for (int i = 0; i < 9; ++i) pose.R(i / 3, i % 3) = rt[i];
        for (int i = 0; i < 3; ++i) pose.t(i) = rt[9 + i];
        double X[3];
        while (read(X, 3)) {
            double uv[2] = {0, 0};
            const bool ok = project(cam, pose, X, uv);
            write({ok ? 1.0 : 0.0, uv[0], uv[1]});
        }
    } else {
        std::fprintf(stderr, "camera_probe: unknown mode %s\n", argv[1]);
        return 2;
    }
    return std::fflush(stdout) == 0 ? 0 : 1;
}
