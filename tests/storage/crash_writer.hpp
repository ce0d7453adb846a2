#pragma once

#include <string>

namespace adit::storage {

/// Command-line flag that makes test_storage run as the crash test's writer process.
inline constexpr const char* kCrashWriterFlag = "--crash-writer";

/// The writer: appends records to the database at `path` forever, writing the index of
/// each committed one to `fd`; returns non-zero on a failure.
int run_crash_writer(const std::string& path, int fd, int round);

}  // namespace adit::storage
