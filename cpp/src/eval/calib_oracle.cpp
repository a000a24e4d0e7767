// oracle_calibration (calib_scenario.hpp): the fit of the calibration itself (calib_fit.cpp) run
// from the truth with part of the truth held. Native only: the evaluation wasm module generates
// and scores, and links no calibration.
#include "calibration/calibration_internal.hpp"
#include "lambdatwist/eval/calib_scenario.hpp"
#include "robust/pnp_problem.hpp"

namespace lambdatwist {

Camera oracle_calibration(const CalibProblem& p, CalibOracleFit fit) {
    using namespace detail;
    std::vector<int> params{kF};
    if (fit == CalibOracleFit::focal_centre_k1k2) params.insert(params.end(), {kCx, kCy});
    if (fit != CalibOracleFit::focal) params.insert(params.end(), {kK1, kK2});
    const std::vector<CalibrationView> views = calib_views(p);
    std::vector<PoseRt> poses;
    for (const CameraPose& pose : p.poses) poses.push_back(to_rt(pose));
    Camera camera = p.camera;
    fit_calibration(views, params, CentrePrior{}, 200, &camera, &poses);
    return camera;
}

}  // namespace lambdatwist
