// oracle_calibration (calib_scenario.hpp): the fit of the calibration itself (calib_fit.cpp) run
// from the truth with part of the truth held. Native only: the evaluation wasm module generates
// and scores, and links no calibration.
#include "calibration/calibration_internal.hpp"
#include "lambdatwist/eval/calib_scenario.hpp"

namespace lambdatwist {

Camera oracle_calibration(const CalibProblem& p, CalibOracleFit fit) {
    using namespace detail;
    std::vector<int> params{kF};
    if (fit == CalibOracleFit::focal_centre_k1k2) params.insert(params.end(), {kCx, kCy});
    if (fit != CalibOracleFit::focal) params.insert(params.end(), {kK1, kK2});
    const std::vector<CalibrationView> views = calib_views(p);
    std::vector<PoseRt> poses(views.size());
    for (std::size_t v = 0; v < views.size(); ++v)
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) poses[v].R[3 * r + c] = p.poses[v].R(r, c);
            poses[v].t[r] = p.poses[v].t(r);
        }
    Camera camera = p.camera;
    fit_calibration(views, params, CentrePrior{}, 200, &camera, &poses);
    return camera;
}

}  // namespace lambdatwist
