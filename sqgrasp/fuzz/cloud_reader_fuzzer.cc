// libFuzzer target for the PCD and PLY readers: every input is written to a
// per-process temporary file and read as .pcd and as .ply. ReadPointCloud()
// may reject it only with std::invalid_argument; anything else (another
// exception, a crash, a sanitizer report, a timeout, running out of memory)
// is a finding. Run it with scripts/fuzz.sh.

#include <pcl/console/print.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "sqgrasp/perception/cloud_io.h"

namespace {

namespace fs = std::filesystem;

// A private directory on tmpfs (/dev/shm) where there is one, else in /tmp.
const fs::path& ScratchDirectory() {
  static const fs::path directory = [] {
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::path("/tmp");
    fs::path dir = base / ("sqgrasp_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::atexit([] { fs::remove_all(ScratchDirectory()); });
    return dir;
  }();
  return directory;
}

void ReadAs(const std::uint8_t* data, std::size_t size, const char* extension) {
  const std::string path = (ScratchDirectory() / (std::string("input") + extension)).string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) {
      std::fprintf(stderr, "cloud_reader_fuzzer: cannot write %s\n", path.c_str());
      std::abort();
    }
  }
  try {
    sqgrasp::ReadPointCloud(path);
  } catch (const std::invalid_argument&) {
    // The one documented way to reject an input.
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  // PCL prints every parse error; at fuzzing speed that is only noise.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ReadAs(data, size, ".pcd");
  ReadAs(data, size, ".ply");
  return 0;
}
