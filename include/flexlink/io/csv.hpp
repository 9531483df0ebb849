#pragma once
/// \file csv.hpp
/// Numeric CSV tables: a header row of column names, then one row of numbers per sample.
/// Writing is atomic (temporary file in the same folder, renamed when complete), so a failed run never
/// leaves a truncated file where a good one was. Reading is strict: errors name the row and column.

#include <string>
#include <vector>

#include "flexlink/table.hpp"

namespace flexlink {

struct CsvReadOptions {
  bool allow_missing = false;  //!< empty cells and "nan" read as NaN instead of being an error
};

//! Reads a CSV file; throws InputError "FILE: row R, column 'NAME': what is wrong" on a bad cell,
//! a ragged row, a duplicate or empty header name, or an empty file. Rows are numbered as in an editor
//! (the header is row 1).
CsvTable read_csv(const std::string& path, const CsvReadOptions& options = {});

//! Writes the table to `path` atomically, each number in the shortest form that reads back to the same double
//! (std::to_chars, locale-independent); throws Error
//! when the file cannot be written. "-" writes to stdout.
void write_csv(const CsvTable& table, const std::string& path);

//! Writes `text` to `path` atomically (temporary name, then rename); throws Error on failure.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace flexlink
