// Set-up shared by the training commands. ml-internal.
#pragma once

#include <cstdint>
#include <string>

namespace ainb::ml {

// Checks that `out`'s folder exists (motion::Error naming `out` otherwise),
// sets the thread count and seeds torch, so a run fails before any work.
void BeginTraining(const std::string& command, const std::string& out, int threads, uint64_t seed);

}  // namespace ainb::ml
