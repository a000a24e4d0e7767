#include "lambdatwist/robust_pose.hpp"
#include "math/vec3.hpp"

namespace lambdatwist {

LAMBDATWIST_COLD const char* to_string(PnPStatus status) {
    switch (status) {
        case PnPStatus::ok: return "ok";
        case PnPStatus::too_few_points: return "too_few_points";
        case PnPStatus::non_finite_input: return "non_finite_input";
        case PnPStatus::degenerate_points: return "degenerate_points";
        case PnPStatus::invalid_camera: return "invalid_camera";
        case PnPStatus::invalid_argument: return "invalid_argument";
        case PnPStatus::no_model: return "no_model";
    }
    return "unknown";
}

}  // namespace lambdatwist
