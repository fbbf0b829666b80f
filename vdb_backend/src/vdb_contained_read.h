// vdb_contained_read.h — reading a .vdb file with OpenVDB so that a damaged
// file cannot take the process down with it.
//
// Runs on: host.  Included only by vdb_backend's sources (it pulls in OpenVDB).
//
// Why: OpenVDB 10 as Debian ships it keeps its assertions, and some damaged
// files reach them (io::DelayedLoadMetadata::getMask aborts on a mask index a
// flipped byte made up) or crash outright (its Blosc reader on a damaged
// block).  Checking the stream ourselves first would mean re-implementing
// the format; instead the read runs in a child process.  The child reads
// every grid fully (no delayed loading: nothing is left to fault in later)
// and writes them, uncompressed, to a private temporary file; the parent
// reads that file — written a moment ago by OpenVDB itself — only once the
// child has exited cleanly.  A child that aborts, crashes or is killed
// becomes one sentence naming the file; an exception in the child becomes
// the same exception's text.  The cost is one uncompressed write and read
// through the page cache, small beside the decompression itself.
#pragma once

#include <openvdb/openvdb.h>

#include <string>

namespace vdbvox {

/// Every grid of the .vdb at `path`, fully read.  Throws vdbvox::Error
/// (naming the file) for a file OpenVDB refuses or dies on, Interrupted when
/// the user interrupts the read.  Where processes cannot be forked, reads in
/// this process.
openvdb::GridPtrVecPtr readVdbGridsContained(const std::string& path);

} // namespace vdbvox
