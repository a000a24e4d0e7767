// The camera of the bench scenarios (PnP, square marker, marker tracking): a pinhole without
// distortion, and its image size (pixels).
#pragma once

namespace lambdatwist {

struct ScenarioCamera {
    double fx, fy, cx, cy;
    double width, height;
};

}  // namespace lambdatwist
