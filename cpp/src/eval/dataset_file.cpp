// Dataset files (kept apart from the generator so that the wasm build has no file I/O).
#include <algorithm>
#include <fstream>

#include "lambdatwist/eval/dataset.hpp"

namespace lambdatwist {

bool write_dataset_file(const std::string& path, const std::vector<Sample>& samples, std::string* error) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    if (!f) {
        *error = "cannot open " + path + " for writing";
        return false;
    }
    std::vector<unsigned char> buffer(kSampleBytes * 4096);
    for (std::size_t i = 0; i < samples.size(); i += 4096) {
        const std::size_t n = std::min<std::size_t>(4096, samples.size() - i);
        samples_to_bytes(samples.data() + i, n, buffer.data());
        f.write(reinterpret_cast<const char*>(buffer.data()), static_cast<std::streamsize>(n * kSampleBytes));
    }
    if (!f) {
        *error = "write to " + path + " failed";
        return false;
    }
    return true;
}

bool read_dataset_file(const std::string& path, std::vector<Sample>* samples, std::string* error) {
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    if (!f) {
        *error = "cannot open " + path;
        return false;
    }
    const std::streamoff size = f.tellg();
    if (size < 0 || size % static_cast<std::streamoff>(kSampleBytes) != 0) {
        *error = path + ": size " + std::to_string(size) + " bytes is not a multiple of " +
                 std::to_string(kSampleBytes) + " (30 float64 per sample)";
        return false;
    }
    f.seekg(0);
    const std::size_t n = static_cast<std::size_t>(size) / kSampleBytes;
    std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
    if (n > 0 && !f.read(reinterpret_cast<char*>(bytes.data()), size)) {
        *error = "read from " + path + " failed";
        return false;
    }
    samples->resize(n);
    bytes_to_samples(bytes.data(), n, samples->data());
    return true;
}

}  // namespace lambdatwist
