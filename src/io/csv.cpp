// Numeric CSV tables: strict reading (every error names its row and column) and full-precision,
// atomic writing (temporary file in the target folder, renamed over the target when complete).
#include "flexlink/io/csv.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <system_error>

#include "flexlink/error.hpp"
#include "flexlink/parse.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>  // fsync
#endif

namespace flexlink {

namespace {

namespace fs = std::filesystem;

std::string errno_text(int error) { return std::error_code(error, std::generic_category()).message(); }

std::string read_whole_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, expected a CSV file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open CSV file (no such file or not readable)");
  std::string data;
  const auto size = fs::file_size(path, ec);
  if (!ec) {
    data.resize(static_cast<std::size_t>(size));
    in.read(data.data(), static_cast<std::streamsize>(data.size()));
    data.resize(static_cast<std::size_t>(in.gcount()));
  } else {  // not a regular file (a pipe): read until the end
    data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (in.bad()) throw InputError(path + ": cannot read CSV file");
  return data;
}

bool is_blank(char c) { return c == ' ' || c == '\t'; }

void trim(const char*& b, const char*& e) {
  while (b < e && is_blank(*b)) ++b;
  while (e > b && is_blank(e[-1])) --e;
}

//! A cell's text for a message, short and on one line.
std::string shown(const char* b, const char* e) {
  const std::size_t limit = 40;
  std::string text(b, static_cast<std::size_t>(e - b) > limit ? b + limit : e);
  if (static_cast<std::size_t>(e - b) > limit) text += "...";
  return text;
}

std::string where(const std::string& path, std::size_t row) { return path + ": row " + std::to_string(row); }

//! Header fields: trimmed, optionally double-quoted ("" inside quotes is one quote).
std::vector<std::string> split_header(const char* b, const char* e, const std::string& path) {
  std::vector<std::string> names;
  const char* p = b;
  while (true) {
    while (p < e && is_blank(*p)) ++p;
    std::string name;
    if (p < e && *p == '"') {
      ++p;
      while (true) {
        if (p >= e) throw InputError(where(path, 1) + ", column " + std::to_string(names.size() + 1) +
                                     ": unterminated quoted column name");
        if (*p == '"') {
          if (p + 1 < e && p[1] == '"') {
            name += '"';
            p += 2;
            continue;
          }
          ++p;
          break;
        }
        name += *p++;
      }
      while (p < e && is_blank(*p)) ++p;
      if (p < e && *p != ',') {
        throw InputError(where(path, 1) + ", column " + std::to_string(names.size() + 1) +
                         ": text after the closing quote of a column name");
      }
    } else {
      const char* q = p;
      while (q < e && *q != ',') ++q;
      const char* ne = q;
      trim(p, ne);
      name.assign(p, ne);
      p = q;
    }
    names.push_back(name);
    if (p >= e) break;
    ++p;  // the comma
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty()) {
      throw InputError(where(path, 1) + ", column " + std::to_string(i + 1) + ": empty column name");
    }
    for (std::size_t k = 0; k < i; ++k) {
      if (names[k] == names[i]) {
        throw InputError(where(path, 1) + ", column '" + names[i] + "': duplicate column name (columns " +
                         std::to_string(k + 1) + " and " + std::to_string(i + 1) + ")");
      }
    }
  }
  return names;
}

//! One cell, strictly: the whole trimmed text must be a finite number (or missing when allowed).
double parse_cell(const char* b, const char* e, const std::string& path, std::size_t row, const std::string& name,
                  bool allow_missing) {
  trim(b, e);
  auto fail = [&](const std::string& what) {
    throw InputError(where(path, row) + ", column '" + name + "': " + what);
  };
  if (b == e) {
    if (allow_missing) return std::numeric_limits<double>::quiet_NaN();
    fail("empty cell, expected a number");
  }
  const ParsedReal r = parse_real(std::string_view(b, static_cast<std::size_t>(e - b)));
  const double x = r.value;
  if (r.status == NumberStatus::OutOfRange) fail("number out of range, got '" + shown(b, e) + "'");
  if (r.status == NumberStatus::NotANumber) fail("expected a number, got '" + shown(b, e) + "'");
  if (std::isnan(x)) {
    if (allow_missing) return std::numeric_limits<double>::quiet_NaN();
    fail("missing value '" + shown(b, e) + "', expected a number");
  }
  if (std::isinf(x)) fail("expected a finite number, got '" + shown(b, e) + "'");
  return x;
}

//! Writes through `write(FILE*)` to a fresh temporary file next to `path`, then renames it over `path`.
template <class Write>
void write_atomically(const std::string& path, Write&& write) {
  if (path == "-") {
    write(stdout);
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) throw Error("cannot write to standard output");
    return;
  }
  const fs::path target(path);
  if (!target.has_filename()) throw Error("cannot write '" + path + "': not a file name");
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");

  std::random_device entropy;
  std::FILE* file = nullptr;
  fs::path temp;
  int error = 0;
  for (int attempt = 0; attempt < 16 && !file; ++attempt) {
    char suffix[32];
    std::snprintf(suffix, sizeof suffix, ".tmp%08x", static_cast<unsigned>(entropy()));
    temp = dir / ("." + target.filename().string() + suffix);
    file = std::fopen(temp.string().c_str(), "wbx");  // x: never reuse someone else's file
    error = errno;
    if (!file && error != EEXIST) break;
  }
  if (!file) throw Error("cannot write '" + path + "': " + errno_text(error));

  // Whatever goes wrong from here, the temporary file goes and the target stays as it was.
  auto abandon = [&](const std::string& what) {
    if (file) std::fclose(file);
    file = nullptr;
    std::remove(temp.string().c_str());
    throw Error("cannot write '" + path + "': " + what);
  };
  try {
    write(file);
  } catch (...) {
    std::fclose(file);
    std::remove(temp.string().c_str());
    throw;
  }
  if (std::fflush(file) != 0 || std::ferror(file)) abandon(errno_text(errno));
#if defined(__unix__) || defined(__APPLE__)
  if (::fsync(fileno(file)) != 0 && errno != EINVAL) abandon(errno_text(errno));  // durable before visible
#endif
  const int closed = std::fclose(file);
  file = nullptr;
  if (closed != 0) abandon(errno_text(errno));
  if (std::rename(temp.string().c_str(), target.string().c_str()) != 0) abandon(errno_text(errno));
}

void put(std::FILE* file, const std::string& text) {
  if (!text.empty() && std::fwrite(text.data(), 1, text.size(), file) != text.size()) {
    throw Error("write failed: " + errno_text(errno));
  }
}

//! A header name, quoted only when a reader would otherwise misread it.
std::string header_field(const std::string& name) {
  const bool plain = !name.empty() && name.find_first_of(",\"\r\n") == std::string::npos &&
                     !is_blank(name.front()) && !is_blank(name.back());
  if (plain) return name;
  std::string out = "\"";
  for (char c : name) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

CsvTable read_csv(const std::string& path, const CsvReadOptions& options) {
  const std::string data = read_whole_file(path);
  const char* p = data.data();
  const char* const end = p + data.size();
  if (data.size() >= 3 && std::memcmp(p, "\xEF\xBB\xBF", 3) == 0) p += 3;  // UTF-8 BOM (spreadsheets)

  auto line_end = [&](const char* from) {
    const void* nl = std::memchr(from, '\n', static_cast<std::size_t>(end - from));
    return nl ? static_cast<const char*>(nl) : end;
  };
  auto content_end = [](const char* b, const char* e) { return e > b && e[-1] == '\r' ? e - 1 : e; };

  if (p == end) throw InputError(path + ": row 1: empty file, expected a header row of column names");
  const char* header_end = line_end(p);
  const char* header_content = content_end(p, header_end);
  {
    const char* hb = p;
    const char* he = header_content;
    trim(hb, he);
    if (hb == he) throw InputError(where(path, 1) + ": expected a header row of column names, got an empty line");
  }
  CsvTable table;
  table.names = split_header(p, header_content, path);
  const std::size_t ncols = table.names.size();
  table.columns.resize(ncols);
  const std::size_t estimate = static_cast<std::size_t>(std::count(header_end, end, '\n'));
  for (auto& column : table.columns) column.reserve(estimate + 1);

  std::size_t row = 1;
  p = header_end < end ? header_end + 1 : end;
  while (p < end) {
    ++row;
    const char* le = line_end(p);
    const char* ce = content_end(p, le);
    if (ce == p) {
      // Blank lines at the very end are a common artefact of editors; anywhere else they are a row.
      bool rest_blank = true;
      for (const char* q = p; q < end && rest_blank; ++q) rest_blank = *q == '\n' || *q == '\r';
      if (rest_blank) break;
    }
    const char* cell = p;
    for (std::size_t c = 0; c < ncols; ++c) {
      const void* comma = std::memchr(cell, ',', static_cast<std::size_t>(ce - cell));
      const char* cell_end = comma ? static_cast<const char*>(comma) : ce;
      if (c + 1 < ncols && !comma) {
        throw InputError(where(path, row) + ": expected " + std::to_string(ncols) + " cells (one per header column), got " +
                         std::to_string(c + 1));
      }
      if (c + 1 == ncols && comma) {
        const std::size_t cells = ncols + static_cast<std::size_t>(std::count(cell_end, ce, ','));
        throw InputError(where(path, row) + ": expected " + std::to_string(ncols) + " cells (one per header column), got " +
                         std::to_string(cells));
      }
      table.columns[c].push_back(parse_cell(cell, cell_end, path, row, table.names[c], options.allow_missing));
      cell = cell_end + 1;
    }
    p = le < end ? le + 1 : end;
  }
  return table;
}

void write_csv(const CsvTable& table, const std::string& path) {
  if (table.names.size() != table.columns.size()) {
    throw Error("write_csv '" + path + "': " + std::to_string(table.names.size()) + " names for " +
                std::to_string(table.columns.size()) + " columns");
  }
  const std::size_t rows = table.rows();
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    if (table.columns[c].size() != rows) {
      throw Error("write_csv '" + path + "': column '" + table.names[c] + "' has " +
                  std::to_string(table.columns[c].size()) + " rows, column '" + table.names[0] + "' has " +
                  std::to_string(rows));
    }
  }
  write_atomically(path, [&](std::FILE* file) {
    std::string buffer;
    for (std::size_t c = 0; c < table.names.size(); ++c) {
      if (c) buffer += ',';
      buffer += header_field(table.names[c]);
    }
    buffer += '\n';
    constexpr std::size_t flush_at = 1 << 20;  // bounded memory for long simulations
    buffer.reserve(flush_at + 4096);
    char number[64];
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t c = 0; c < table.columns.size(); ++c) {
        // to_chars, not printf, whatever the C locale says: the shortest digits that read back to the same
        // double (exact round trip; 120-130 ns a number against 165-170 ns for 17 fixed significant digits here,
        // and 6 % fewer bytes).
        const auto result = std::to_chars(number, number + sizeof number, table.columns[c][r]);
        if (c) buffer += ',';
        buffer.append(number, result.ptr);
      }
      buffer += '\n';
      if (buffer.size() >= flush_at) {
        put(file, buffer);
        buffer.clear();
      }
    }
    put(file, buffer);
  });
}

void write_file_atomically(const std::string& path, const std::string& text) {
  write_atomically(path, [&](std::FILE* file) { put(file, text); });
}

}  // namespace flexlink
