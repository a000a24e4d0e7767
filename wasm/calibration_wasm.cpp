// The C ABI of the production wasm module, its calibration part: calibrate_camera
// (lambdatwist/calibration.hpp). Layouts (wasm/abi.json): calibration_options in,
// calibration_result and one calibration_view per view out. Runs once a calibration, so the wasm
// build compiles it for size; the fit it calls stays at the default level. Compiled natively
// too, into lambdatwist-native (calib-run), so that tests compare the module's bits with it.
#include <cstdint>
#include <vector>

#include "lambdatwist/calibration.hpp"
#include "calibration_abi.hpp"
#include "wasm_abi.hpp"

using namespace lambdatwist;

namespace {

namespace res = c_abi::calibration_result;
namespace view = c_abi::calibration_view;

static_assert(res::stddev - res::camera == c_abi::camera::doubles, "calibration_result: camera");
static_assert(view::rms - view::pose == c_abi::pose::doubles, "calibration_view: pose");

}  // namespace

// pixels: 2 sum(counts) doubles, points: 3 sum(counts), view k's after view k - 1's; counts: the
// views' point counts. result: calibration_result; view_results: views x calibration_view. Both
// are written whatever the status (zeros and identity poses where there is no calibration). Returns the
// CalibrationStatus.
LT_EXPORT std::int32_t lt_calibrate_camera(const double* pixels, const double* points, const std::int32_t* counts,
                                           std::int32_t views, double width, double height, const double* options,
                                           double* result, double* view_results) {
    std::vector<CalibrationView> list;
    long offset = 0;
    for (std::int32_t k = 0; k < views; ++k) {
        list.push_back({pixels + 2 * offset, points + 3 * offset, counts[k]});
        offset += counts[k] > 0 ? counts[k] : 0;
    }
    CalibrationResult r;
    const CalibrationStatus s = calibrate_camera(list, width, height, wasm::decode_calibration_options(options), &r);
    wasm::encode_camera(r.camera, result + res::camera);
    wasm::encode_camera(r.stddev, result + res::stddev);
    using R = CalibrationResult;
    wasm::encode_fields(r, result, wasm::field_at(res::distortion, &R::distortion),
                        wasm::field_at(res::principal_point_estimated, &R::principal_point_estimated),
                        wasm::field_at(res::rms, &R::rms), wasm::field_at(res::sigma, &R::sigma),
                        wasm::field_at(res::degrees_of_freedom, &R::degrees_of_freedom),
                        wasm::field_at(res::iterations, &R::iterations),
                        wasm::field_at(res::views_used, &R::views_used));
    for (std::int32_t k = 0; k < views; ++k) {
        double* out = view_results + k * view::doubles;
        const CalibrationViewResult v =
            k < static_cast<std::int32_t>(r.views.size()) ? r.views[k] : CalibrationViewResult{};
        encode_pose(v.pose, out + view::pose);
        out[view::rms] = v.rms;
        out[view::used] = s == CalibrationStatus::ok && v.used;
    }
    return static_cast<std::int32_t>(s);
}
