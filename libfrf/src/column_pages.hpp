// SPDX-License-Identifier: GPL-3.0-or-later
// Internal: page-fault hints for the large columns of the CSV reader (csv_table.cpp). The
// first touch of each 4 KiB page of a freshly reserved column is a page fault, and on a
// virtual machine these faults can cost more than parsing the numbers. Hints only: without
// effect off Linux, on kernels without the madvise flags, or where transparent huge pages are
// off. Not installed.
#pragma once

#include <cstddef>
#include <vector>

namespace frf::detail {

/// column.reserve(capacity), asking for transparent huge pages for the storage of a large
/// column (4 MiB or more), as numpy does for its large arrays.
void reserve_column(std::vector<double>& column, std::size_t capacity);

/// Faults in the pages of values [first, last) of a column's reserved storage from the calling
/// thread, so that threads filling parts of one column share the cost of the first touch
/// (Linux 5.14 and later).
void prefault(std::vector<double>& column, std::size_t first, std::size_t last);

}  // namespace frf::detail
