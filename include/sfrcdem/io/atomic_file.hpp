#pragma once
// Outputs are written to a temporary file in the same folder and renamed over the target,
// so a reader (or a crash) never sees a half-written file.
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "sfrcdem/core/error.hpp"

namespace sfrcdem::io {

inline void write_file_atomically(const std::filesystem::path& path, std::string_view contents) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw SimulationError("cannot write " + tmp.string());
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) throw SimulationError("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace sfrcdem::io
