// Checkpoint files: a StateRecord stored in HDF5 (written atomically) and read back bit-exactly.
#pragma once

#include <filesystem>

#include "sphflood/core/state_record.hpp"

namespace sphflood::io {

// Writes `record` to an HDF5 file. Every key becomes a dataset at that path ("envelopes/max_depth"
// is dataset max_depth in group envelopes; groups are created as needed):
//   arrays   -> 1-D IEEE float64 dataset (length 0 allowed)
//   integers -> 1-D int64 dataset
//   scalars  -> scalar float64 dataset
//   texts    -> scalar variable-length UTF-8 string dataset (stops at an embedded NUL)
// The root group carries the attributes format = "sphflood-state", format_version = 2 and
// software = "sphflood <version>", which read_state checks. Doubles are stored as little-endian
// IEEE 754 without conversion, so every value (NaN payloads included) comes back bit-identical.
//
// The file is written under a hidden temporary name in the same folder (".<name>.partial"),
// flushed to disk (fsync) and renamed over `path`, so a crash or a full disk never leaves a
// half-written checkpoint under the final name, and an older checkpoint of that name stays
// intact until the new one is complete. Keys are checked first (see StateRecord): a malformed or
// duplicated key throws Error before anything is written. Any HDF5 or file-system failure throws
// Error (exit code kBadInput) naming the path and removes the temporary file.
//
// The HDF5 library on Debian is built without thread safety: do not call this concurrently with
// other HDF5 work.
void write_state(const std::filesystem::path& path, const StateRecord& record);

// Reads a file written by write_state. Throws InputError naming the path when the file does not
// exist, is not HDF5 (corrupt, truncated), is HDF5 but not a sphflood state file, has another
// format version (its keys differ), or holds a dataset of a type or shape write_state never
// produces. The record's `source` names the file and its version for the reads' messages.
StateRecord read_state(const std::filesystem::path& path);

}  // namespace sphflood::io
