#pragma once
/// \file table.hpp
/// A numeric table of named columns: what a simulation, a plan or a recording produces and io/csv.hpp reads
/// and writes. Below every layer (like error.hpp), so that the simulator returns one without knowing CSV.

#include <string>
#include <vector>

namespace flexlink {

//! Column-major numeric table.
struct CsvTable {
  std::vector<std::string> names;            //!< header, one per column
  std::vector<std::vector<double>> columns;  //!< columns[c][r]; all the same length

  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  //! Index of a column by name, or -1.
  int find(const std::string& name) const;
  //! Column by name; throws InputError naming the column and `origin` when it is absent.
  const std::vector<double>& column(const std::string& name, const std::string& origin = "") const;
};

}  // namespace flexlink
