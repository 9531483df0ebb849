#include "flexlink/table.hpp"

#include "flexlink/error.hpp"

namespace flexlink {

int CsvTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

const std::vector<double>& CsvTable::column(const std::string& name, const std::string& origin) const {
  const int i = find(name);
  if (i >= 0 && static_cast<std::size_t>(i) < columns.size()) return columns[static_cast<std::size_t>(i)];
  std::string known;
  for (std::size_t k = 0; k < names.size(); ++k) known += (k ? ", " : "") + names[k];
  throw InputError((origin.empty() ? std::string() : origin + ": ") + "no column '" + name + "' (columns: " +
                   (known.empty() ? "none" : known) + ")");
}

}  // namespace flexlink
