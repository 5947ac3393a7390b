// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

namespace frf {

/// Writes a file so that it appears complete or not at all (docs/FORMATS.md, introduction: "a
/// failed run never leaves a half-written file").
///
/// `write` fills a stream that goes to a new temporary file with a unique name in the folder of
/// `path` (".NAME.<random>.tmp", created with O_EXCL). When `write` returns and the stream is
/// still good, the data are flushed and synced to disk, and the temporary is renamed onto `path`,
/// atomically replacing any file already there. `path` "-" writes to std::cout directly (no
/// temporary; what was written before a failure cannot be taken back).
///
/// Throws frf::InputError(path, 0, "output", "cannot write: <strerror>") when the temporary
/// cannot be created, written, synced or renamed, or when `write` leaves the stream failed;
/// rethrows whatever `write` throws. On every failure the temporary is removed and a file
/// already at `path` is left untouched.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

}  // namespace frf
