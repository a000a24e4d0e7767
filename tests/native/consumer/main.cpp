#include <lambdatwist/p3p.hpp>

#include <cstdio>

int main() {
    const Eigen::Vector3d x[3] = {{0, 0, 5}, {1, 0, 6}, {0, 1, 4}};
    const Eigen::Vector3d y[3] = {x[0], x[1], x[2]};  // camera at the origin: bearings = points
    lambdatwist::CameraPose poses[4];
    const int n = lambdatwist::p3p(y, x, poses);
    std::printf("poses: %d\n", n);
    return n > 0 ? 0 : 1;
}
