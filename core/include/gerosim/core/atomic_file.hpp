#pragma once
// Atomic output: write to a temporary file beside the target, then rename over it, so a
// crash or a full disk never leaves a half-written result where a good one used to be.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace gerosim {

/// Calls write(stream) on a temporary file in the target's folder and renames it to path.
/// Creates missing parent folders. Throws IoError (the temporary file is removed) on failure.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool binary = false);

/// Convenience overload for text already in memory.
void write_file_atomically(const std::filesystem::path& path, std::string_view contents);

}  // namespace gerosim
