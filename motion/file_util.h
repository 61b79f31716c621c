// Small file helpers: bounded reads and atomic writes.
#pragma once

#include <string>

namespace ainb::motion {

// Reads a whole file; throws Error("PATH: ...") when it cannot be read.
std::string ReadFileBytes(const std::string& path);
// Writes bytes to PATH.tmp-XXXX in the same folder, then renames over path,
// so a failed write never leaves a partial file. Throws Error naming path.
void WriteFileAtomic(const std::string& path, const std::string& bytes);
// Lower-case extension including the dot (".bvh"), or "".
std::string FileExtension(const std::string& path);

}  // namespace ainb::motion
