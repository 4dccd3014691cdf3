// The `fuse` job over streams: JSON Lines records in, JSON Lines frames out, one message per bad
// record on the error stream. The CLI is a thin layer over this; tests drive it on strings.
//
// Thread-safety: one call per Integrator at a time.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>

#include "contactfuse/core/integrator.hpp"
#include "contactfuse/streams/log_input.hpp"  // kDefaultMaxRecordBytes

namespace contactfuse {

struct FuseStats {
  std::size_t records = 0;  ///< non-blank lines read
  std::size_t rejected = 0;  ///< records skipped for a reason printed on the error stream
  std::size_t frames = 0;  ///< frames written
  std::size_t pending_clouds = 0;  ///< clouds fused after the last frame (no frame rule met since)
  std::size_t failed_frames = 0;  ///< clouds fused whose frame could not be built (out of memory)
  /// Frames that had more contacts than CondensationConfig::max_contacts, and the contacts they left
  /// out (each such frame says how many in "contacts_dropped").
  std::size_t frames_dropping_contacts = 0, contacts_dropped = 0;
  bool write_failed = false;  ///< the output stream failed; reading stopped there
  bool damaged = false;  ///< a .cfl log ended at damage (reported on the error stream)
};

struct FuseStreamOptions {
  std::size_t max_record_bytes = kDefaultMaxRecordBytes;  ///< longer lines are rejected unparsed
};

/// Reads records until end of input (or until writing fails; a read error sets in.bad()). It reads
/// whatever the stream's buffer holds at once; an unbuffered stream (std::cin while synced with
/// stdio) works but is read a byte at a time. A bad record is reported as
/// "INPUT:LINE: reason", skipped, and changes no state. Every frame is written and flushed as soon as
/// it is emitted.
[[nodiscard]] FuseStats fuse_stream(std::istream& in, const std::string& input_name, std::ostream& out,
                                    std::ostream& err, Integrator& integrator, const FuseStreamOptions& options = {});

/// The same over a log in either format (log_input.hpp). A .cfl log's records are its chunks: a bad
/// one is reported as "INPUT: chunk N (byte O): reason", and a log that ends at damage is fused up to
/// it, then "INPUT: byte O, chunk N: why" is reported and stats.damaged set. The frames are those of
/// the same log in JSON Lines, byte for byte. Throws InputError for a .cfl sensor log.
[[nodiscard]] FuseStats fuse_log(LogInput& log, std::ostream& out, std::ostream& err, Integrator& integrator,
                                 const FuseStreamOptions& options = {});

}  // namespace contactfuse
