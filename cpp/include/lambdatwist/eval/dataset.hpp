// The one synthetic data generator of the project (native tool, wasm module and bench all use
// it), and the dataset file format.
//
// Samples are bit-identical on every platform for a given (dataset, seed): the generator uses
// its own xoshiro256** stream, its own Gaussian (Marsaglia's polar method with a log built from
// basic operations) and explicit scalar arithmetic, and the library is compiled without fused
// multiply-add. Sample k of a stream does not depend on how many samples are requested.
//
// File format: headerless little-endian float64, 30 values per sample:
//   y1 y2 y3 (9: unit bearings), x1 x2 x3 (9: world points), R (9, row-major), t (3),
// with lambda_i y_i = R x_i + t.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lambdatwist/random.hpp"

namespace lambdatwist {

struct Sample {
    Eigen::Vector3d y[3];  // unit bearings
    Eigen::Vector3d x[3];  // world points
    Eigen::Matrix3d R;     // generating pose
    Eigen::Vector3d t;
};

enum class Dataset {
    generic,          // paper Sect. 4.1: (u, v) in [-1, 1]^2, depth in [0.1, 10]
    narrow,           // AR marker: points within a tan(2 deg) square window, depth in [1, 50]
    near_degenerate,  // generic, then x3 moved to 1e-3 |x1 - x2| off the line x1 x2
    wide_depth,       // generic with depth in [0.1, 100]
    extreme_depth,    // two points at depth [0.05, 1], one 1e4 to 3e4 times farther; (u, v) in [-1.5, 1.5]^2
    narrow_far,       // found by search (kNarrowFar below): a +-5 deg view, one point 1e4 times deeper
};
constexpr int kDatasetCount = 6;

constexpr int kSampleDoubles = 30;
constexpr std::size_t kSampleBytes = kSampleDoubles * sizeof(double);

const char* to_string(Dataset dataset);
bool parse_dataset(const std::string& name, Dataset* dataset);  // "generic", "narrow", ...
// Comma-separated list of the names parse_dataset accepts.
const char* dataset_names();

// A family of scenes with six knobs, spanning the datasets above and the space between them:
// the configuration search of lambdatwist-peers (cpp/tools/peers) draws families and keeps
// the one where lambdatwist does worst against PoseLib's Ding et al.; SEARCHED_FAMILY below is
// that family, the `searched` dataset. Image points (u, v) lie in a square window of half-side
// `window` fov centred anywhere in [-fov, fov]^2; depths are uniform in [z_near, z_near *
// depth_ratio]; one point (index drawn) is then moved far_ratio times deeper; if line_offset
// < 1, x3 is moved to line_offset |x2 - x1| off the line x1 x2 (as near-degenerate).
struct SceneFamily {
    double fov = 1;            // half-width of the image, tan of the half angle
    double window = 1;         // (0, 1]: the points' window, relative to fov
    double z_near = 0.1;       // > 0
    double depth_ratio = 100;  // >= 1
    double far_ratio = 1;      // >= 1: one point this much deeper
    double line_offset = 1;    // (0, 1]: below 1, x3 this close to the line x1 x2
};

// narrow-far: a telephoto view (+-4.9 deg, the points within +-1 deg of each other), depths 0.5
// to 16, one point 1e4 times deeper: rounded, the family where `lambdatwist-peers search --seed 1
// --candidates 150 --samples 20000` (300 families of 2e4 samples) found lambdatwist doing worst
// against PoseLib's Ding et al. (fov 0.086, window 0.198, z_near 0.505, depth_ratio 32.2,
// far_ratio 1e4, line_offset 0.99). The search's results: docs/benchmarks.md, "Datasets: the
// narrow-far search".
inline constexpr SceneFamily kNarrowFar = {0.086, 0.2, 0.5, 32, 1e4, 1};

class SampleGenerator {
public:
    SampleGenerator(Dataset dataset, std::uint64_t seed);
    SampleGenerator(const SceneFamily& family, std::uint64_t seed);
    Sample next();
    double uniform(double lo, double hi);  // [lo, hi)
    // Standard Gaussian from the same stream (also drawn by the PnP bench scenario).
    double normal();

private:
    bool draw(Sample& s);  // one attempt; false if rejected
    bool draw_family(Sample& s);

    Dataset dataset_;
    bool family_draw_ = false;
    SceneFamily family_;
    Xoshiro256 rng_;
    bool has_spare_ = false;
    double spare_ = 0;
};

// A fourth correspondence for each sample, drawn from the same pose with the dataset's
// protocol (for solvers that need four points, e.g. OpenCV's solvePnP): (u, v) and depth as for
// the dataset's points (for `narrow`, in the tan(2 deg) window around the sample's three image
// points), x4 = R^T (z (u, v, 1) - t), y4 its unit bearing. Its own stream, so the samples do
// not change.
class FourthPointGenerator {
public:
    FourthPointGenerator(Dataset dataset, std::uint64_t seed);
    void next(const Sample& sample, Eigen::Vector3d* y4, Eigen::Vector3d* x4);

private:
    Dataset dataset_;
    SampleGenerator rng_;
};

std::vector<Sample> generate_samples(Dataset dataset, std::size_t n, std::uint64_t seed);

void encode_sample(const Sample& s, double out[kSampleDoubles]);
Sample decode_sample(const double in[kSampleDoubles]);

// Little-endian conversion of whole samples (identity on little-endian hosts).
void samples_to_bytes(const Sample* samples, std::size_t n, unsigned char* out);
void bytes_to_samples(const unsigned char* in, std::size_t n, Sample* out);

// Returns false and sets *error on I/O failure or a size that is not a multiple of 240 bytes.
bool write_dataset_file(const std::string& path, const std::vector<Sample>& samples, std::string* error);
bool read_dataset_file(const std::string& path, std::vector<Sample>* samples, std::string* error);

}  // namespace lambdatwist
