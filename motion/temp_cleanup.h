// Temp files of interrupted writes: WriteFileAtomic (file_util.h) registers
// each temp file it is writing; on SIGINT, SIGTERM or SIGHUP the handler
// installed here unlinks the registered ones and lets the signal end the
// process as it would have (same exit status). kill -9 cannot be caught:
// the next write to the same target removes what it left.
#pragma once

namespace ainb::motion {

// Installs the handlers (once; later calls do nothing). Call early in main.
void RemoveTempFilesOnSignals();

// How many temp files are being written right now (for tests).
int TempFilesInFlight();

}  // namespace ainb::motion
