// Small file helpers: bounded reads and atomic writes.
#pragma once

#include <string>

namespace ainb::motion {

// Reads a whole file; throws Error("PATH: ...") when it cannot be read.
std::string ReadFileBytes(const std::string& path);
// Writes bytes to PATH.tmp-<pid>-<n> in the same folder, fsyncs it, then
// renames it over path, so a failed or killed write never leaves a partial
// file: path is the old file or the complete new one. An existing file keeps
// its mode; through a symbolic link the file it points to is replaced (the
// link stays). Temp files of path left by processes no longer running (kill
// -9) are removed first; on SIGINT/SIGTERM/SIGHUP the temp file is removed
// when the program installed motion::RemoveTempFilesOnSignals(). Throws
// Error naming path.
void WriteFileAtomic(const std::string& path, const std::string& bytes);
// JSON text (nlohmann's dump with this indent) that never throws on strings
// that are not UTF-8 (Linux paths are bytes): invalid bytes become U+FFFD.
// Json is nlohmann::json or ordered_json.
template <typename Json>
std::string JsonText(const Json& j, int indent = 2) {
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

// Lower-case extension including the dot (".bvh"), or "".
std::string FileExtension(const std::string& path);

}  // namespace ainb::motion
