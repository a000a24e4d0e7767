// The calibration_options layout (wasm/abi.json) both ways: lt_calibrate_camera reads it
// (calibration_wasm.cpp), and the calibration bench's problems carry it (encode_calib_problem,
// cpp/src/eval/calib_scenario.cpp), so that the two cannot disagree on a field.
#pragma once

#include "abi.hpp"
#include "lambdatwist/calibration.hpp"

namespace lambdatwist::wasm {

// The options' flags and plain numbers, each at its offset in the layout; distortion and
// max_iterations, which decoding checks, are apart.
constexpr struct {
    int at;
    bool CalibrationOptions::*field;
} kCalibrationFlags[] = {{c_abi::calibration_options::fix_aspect_ratio, &CalibrationOptions::fix_aspect_ratio},
                         {c_abi::calibration_options::fix_principal_point, &CalibrationOptions::fix_principal_point},
                         {c_abi::calibration_options::reduce_model, &CalibrationOptions::reduce_model}};
constexpr struct {
    int at;
    double CalibrationOptions::*field;
} kCalibrationNumbers[] = {
    {c_abi::calibration_options::principal_point_prior, &CalibrationOptions::principal_point_prior},
    {c_abi::calibration_options::outlier_ratio, &CalibrationOptions::outlier_ratio}};

inline void encode_calibration_options(const CalibrationOptions& c, double* out) {
    namespace o = c_abi::calibration_options;
    for (const auto& f : kCalibrationFlags) out[f.at] = c.*f.field;
    for (const auto& f : kCalibrationNumbers) out[f.at] = c.*f.field;
    out[o::distortion] = static_cast<int>(c.distortion);
    out[o::max_iterations] = c.max_iterations;
}

// Any non-zero flag is true; an out-of-range distortion or max_iterations becomes an invalid
// value that the core rejects.
inline CalibrationOptions decode_calibration_options(const double* in) {
    namespace o = c_abi::calibration_options;
    const double d = in[o::distortion], it = in[o::max_iterations];
    CalibrationOptions c;
    for (const auto& f : kCalibrationFlags) c.*f.field = in[f.at] != 0;
    for (const auto& f : kCalibrationNumbers) c.*f.field = in[f.at];
    c.distortion = static_cast<DistortionModel>(d >= 0 && d < c_abi::distortion_model_count ? static_cast<int>(d) : 99);
    c.max_iterations = it >= 1 && it <= 2147483647.0 ? static_cast<int>(it) : 0;
    return c;
}

}  // namespace lambdatwist::wasm
