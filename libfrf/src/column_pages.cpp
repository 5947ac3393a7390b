// SPDX-License-Identifier: GPL-3.0-or-later
#include "column_pages.hpp"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace frf::detail {
namespace {

/// Columns smaller than this get no huge-page hint: a huge page is 2 MiB.
constexpr std::size_t kHugePageMinBytes = std::size_t{4} << 20;

}  // namespace

void reserve_column(std::vector<double>& column, std::size_t capacity) {
  column.reserve(capacity);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  static const auto kPage = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  const std::size_t bytes = column.capacity() * sizeof(double);
  if (bytes < kHugePageMinBytes) return;
  char* const begin = reinterpret_cast<char*>(column.data());
  const std::size_t lead = (kPage - reinterpret_cast<std::uintptr_t>(begin) % kPage) % kPage;
  madvise(begin + lead, (bytes - lead) / kPage * kPage, MADV_HUGEPAGE);
#endif
}

void prefault(std::vector<double>& column, std::size_t first, std::size_t last) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  static const auto kPage = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  if (last <= first) return;
  char* const begin = reinterpret_cast<char*>(column.data() + first);
  const std::size_t lead = reinterpret_cast<std::uintptr_t>(begin) % kPage;
  madvise(begin - lead, lead + (last - first) * sizeof(double), MADV_POPULATE_WRITE);
#else
  (void)column;
  (void)first;
  (void)last;
#endif
}

}  // namespace frf::detail
