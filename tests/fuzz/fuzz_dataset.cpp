// libFuzzer harness for the dataset file reader (read_dataset_file, what the native tool's
// solve/accuracy/bench commands load) and what the tool does with the samples it read: solve,
// score against the file's own "truth" pose, accumulate and print the report, and draw a
// fourth point from that pose. The file holds the fuzz bytes verbatim. Invariants: the read
// succeeds exactly when the size is a multiple of 240 bytes, with size / 240 samples that
// write back to the same bytes; scores and the report are well-formed (no NaN error, counts
// adding up), whatever NaN or infinity the file holds.
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "fuzz_input.hpp"

using namespace lambdatwist;

static std::string scratch_file() {
    // One file per fuzzing process (libFuzzer -jobs runs several), in tmpfs where available.
    const char* dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    // The pid at a fixed width: the reader's messages quote the path, and a path whose length
    // changed from run to run would change the code they run, and so libFuzzer's choices.
    char pid[16];
    std::snprintf(pid, sizeof pid, "%010d", static_cast<int>(getpid()));
    return std::string(dir) + "/lambdatwist-fuzz-dataset-" + pid + ".bin";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::string path = scratch_file();
    FILE* f = std::fopen(path.c_str(), "wb");
    fuzz::check(f != nullptr, "scratch file opens");
    fuzz::check(std::fwrite(data, 1, size, f) == size && std::fclose(f) == 0, "scratch file written");

    std::vector<Sample> samples;
    std::string error;
    const bool ok = read_dataset_file(path, &samples, &error);
    fuzz::check(ok == (size % kSampleBytes == 0), "read succeeds exactly on a multiple of 240 bytes");
    if (!ok) {
        fuzz::check(!error.empty(), "a failed read says why");
        return 0;
    }
    fuzz::check(samples.size() == size / kSampleBytes, "size / 240 samples");
    std::vector<unsigned char> back(size);
    samples_to_bytes(samples.data(), samples.size(), back.data());
    fuzz::check(size == 0 || std::memcmp(back.data(), data, size) == 0, "samples write back to the same bytes");

    AccuracyAccumulator acc;
    FourthPointGenerator fourth(Dataset::generic, 1);
    for (const Sample& s : samples) {
        CameraPose poses[4];
        P3PStatus status;
        const int n = p3p(s.y, s.x, poses, &status);
        fuzz::Problem p;
        for (int i = 0; i < 3; ++i) {
            p.y[i] = s.y[i];
            p.x[i] = s.x[i];
        }
        fuzz::check_result(p, poses, n, status);
        const SampleScore score = score_sample(s, poses, n);
        fuzz::check(!std::isnan(score.error) && score.error >= 0, "score error >= 0, not NaN");
        fuzz::check(score.solutions == n && score.unique + score.duplicates + score.invalid == n,
                    "score counts add up");
        acc.add(score);
        Eigen::Vector3d y4, x4;
        fourth.next(s, &y4, &x4);  // garbage pose in, anything out: only memory safety is asked
    }
    const AccuracyReport r = acc.report();
    fuzz::check(r.samples == samples.size() && r.successes + r.failures == r.samples, "report counts add up");
    for (double v : {r.p50, r.p90, r.p99, r.p999, r.max_error, r.mean_solutions})
        fuzz::check(!std::isnan(v), "report has no NaN");
    fuzz::check(r.p50 <= r.p90 && r.p90 <= r.p99 && r.p99 <= r.p999 && r.p999 <= r.max_error, "percentiles ordered");
    const std::string json = to_json(r, "\"dataset\":\"file\","), text = to_text(r);
    fuzz::check(json.front() == '{' && json.back() == '}' && json.find("nan") == std::string::npos, "JSON well-formed");
    fuzz::check(text.find("samples") == 0, "text report well-formed");
    return 0;
}
