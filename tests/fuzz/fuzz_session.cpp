// libFuzzer harness: bytes as a studio session file (app/studio/session.h).
// Only motion::Error may escape; a session that parses writes and re-reads
// to the same session.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "app/studio/session.h"
#include "motion/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const ainb::studio::StudioSession s = ainb::studio::SessionFromJson(text, "fuzz.json");
    const std::string again = ainb::studio::SessionToJson(s);
    if (ainb::studio::SessionToJson(ainb::studio::SessionFromJson(again, "again.json")) != again) std::abort();
  } catch (const ainb::motion::Error&) {
  }
  return 0;
}
