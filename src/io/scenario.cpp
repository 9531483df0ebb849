// Scenario loader (contract v1, DESIGN.md): YAML via yaml-cpp into the plain structs of scenario.hpp.
// Strict by design: every key is checked against the keys its section allows, every value against its
// type and physical range, and every message is one line "FILE:LINE:COL: KEY.PATH: what is wrong".
#include "flexlink/io/scenario.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <system_error>
#include <utility>

#include "flexlink/error.hpp"
#include "flexlink/parse.hpp"
#include "flexlink/sim/sensors.hpp"
#include "flexlink/format.hpp"

namespace flexlink {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxModes = 50;
constexpr int kDefaultElements = 24;   // FEM elements when modes.elements is not given
constexpr int kMaxElements = 1000;     // dense eigenproblem of 2·elements DOFs
constexpr int kMaxFunctions = 200;     // polynomial admissible functions

//! A YAML node together with the key path and the position that messages about it name.
struct Value {
  YAML::Node node;
  std::string path;
  YAML::Mark mark;
};

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string index_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

//! Text as written in the file, kept on one line and short, for the "got ..." part of messages.
std::string shown(const std::string& text, std::size_t limit = 60) {
  std::string out;
  for (char c : text) {
    if (out.size() >= limit) {
      out += "...";
      break;
    }
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else {
      out += c;
    }
  }
  return out;
}

bool is_quoted(const YAML::Node& node) {
  return node.Tag() == "!" || node.Tag() == "tag:yaml.org,2002:str";
}

//! What a node is, for "expected X, got Y".
std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Scalar:
      return is_quoted(node) ? "the string \"" + shown(node.Scalar()) + "\"" : "'" + shown(node.Scalar()) + "'";
    default: return "an undefined value";
  }
}

//! A computed number (a gap, an overlap) for messages: 6 significant digits, so 0.35 − 0.3 reads 0.05.
std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

enum class NumberText { Integer, Decimal, NonFinite, Other };

//! Classifies a plain scalar: YAML core-schema decimals and integers (exponent without a dot accepted,
//! as people write 1e-3), the non-finite spellings, or anything else (hex, words, units, commas).
NumberText classify_number(const std::string& s) {
  std::size_t i = 0;
  const std::size_t n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  const std::string rest = lower(s.substr(i));
  if (rest == ".inf" || rest == ".nan" || rest == "inf" || rest == "nan" || rest == "infinity") {
    return NumberText::NonFinite;
  }
  auto digit = [&](std::size_t k) { return k < n && std::isdigit(static_cast<unsigned char>(s[k])); };
  std::size_t mantissa_digits = 0;
  bool integer = true;
  while (digit(i)) ++i, ++mantissa_digits;
  if (i < n && s[i] == '.') {
    integer = false;
    ++i;
    while (digit(i)) ++i, ++mantissa_digits;
  }
  if (mantissa_digits == 0) return NumberText::Other;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    integer = false;
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    if (!digit(i)) return NumberText::Other;
    while (digit(i)) ++i;
  }
  if (i != n) return NumberText::Other;
  return integer ? NumberText::Integer : NumberText::Decimal;
}

//! Levenshtein distance, for "did you mean" on a mistyped key.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string join(const std::vector<std::string>& items, const char* separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  return out;
}

bool digits_only(const std::string& s, std::size_t from, std::size_t to) {
  if (from >= to) return false;
  for (std::size_t i = from; i < to; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
  }
  return true;
}

//! True when `column` is (or has the pattern of) a column flexsim writes itself (CLI contract v1).
bool is_builtin_column(const std::string& column) {
  static const char* const fixed[] = {"t", "tip_x", "tip_y", "kinetic_energy", "potential_energy", "contact"};
  for (const char* name : fixed) {
    if (column == name) return true;
  }
  static const char* const numbered[] = {"theta", "dtheta", "tau", "lambda", "gap"};
  for (const char* prefix : numbered) {
    const std::string p = prefix;
    if (column.compare(0, p.size(), p) == 0 && digits_only(column, p.size(), column.size())) return true;
  }
  static const char* const modal[] = {"delta", "ddelta"};  // deltaI_J
  for (const char* prefix : modal) {
    const std::string p = prefix;
    if (column.compare(0, p.size(), p) != 0) continue;
    const std::size_t underscore = column.find('_', p.size());
    if (underscore != std::string::npos && digits_only(column, p.size(), underscore) &&
        digits_only(column, underscore + 1, column.size())) {
      return true;
    }
  }
  return false;
}

//! Sensor names become CSV columns, so they stay within a safe alphabet.
bool is_valid_column_name(const std::string& name) {
  if (name.empty()) return false;
  const unsigned char first = static_cast<unsigned char>(name[0]);
  if (!std::isalpha(first) && first != '_') return false;
  return std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  });
}

fs::path resolve(const fs::path& base_dir, const std::string& file) {
  const fs::path p(file);
  return (p.is_absolute() ? p : base_dir / p).lexically_normal();
}

class Parser {
 public:
  Parser(std::string origin, std::string base_dir)
      : origin_(std::move(origin)), base_dir_(base_dir.empty() ? "." : base_dir) {}

  Scenario parse(const std::string& text);

 private:
  //! A YAML map whose keys were checked against the keys its section allows (in file order).
  class Map {
   public:
    Map(const Parser& parser, const Value& value, std::vector<std::string> allowed,
        const std::vector<std::pair<std::string, std::string>>& unavailable = {});

    const Value* find(const std::string& key) const;
    //! The entry, or an error at the map ("missing") saying what the key should hold.
    const Value& require(const std::string& key, const std::string& expected) const;
    //! Error on the first present key outside `keys`: it belongs to another variant of the section.
    void only(const std::vector<std::string>& keys, const std::string& variant) const;
    const Value& self() const { return self_; }

   private:
    const Parser& parser_;
    Value self_;
    std::vector<std::pair<std::string, Value>> entries_;
    std::vector<YAML::Mark> key_marks_;
  };

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& path, const std::string& what) const;
  [[noreturn]] void fail(const Value& value, const std::string& what) const {
    fail(value.mark, value.path, what);
  }

  // Typed readers: each checks the YAML type and throws with the value's path and position.
  double real(const Value& v) const;
  double positive(const Value& v) const;
  double nonnegative(const Value& v) const;
  double fraction(const Value& v) const;  // 0 ≤ x < 1
  long integer(const Value& v) const;
  bool boolean(const Value& v) const;
  std::string text(const Value& v) const;
  std::vector<Value> list(const Value& v) const;
  //! `size` items: a list of that size, or a bare scalar when size is 1.
  std::vector<Value> items(const Value& v, std::size_t size, const std::string& per) const;
  std::vector<double> reals(const Value& v, std::size_t size, const std::string& per, bool nonneg) const;
  template <class E>
  E choice(const Value& v, const std::vector<std::pair<std::string, E>>& options,
           const std::vector<std::pair<std::string, std::string>>& unavailable = {}) const;

  // Sections, in dependency order (links fix the joint and mode counts the others are checked against).
  LinkSpec link(const Value& v) const;
  //! `sections`: contiguous, in order, covering [0, length] (ends snapped together).
  std::vector<LinkSection> link_sections(const Value& v, double length) const;
  //! `point_masses`: positions strictly increasing in (0, length], masses > 0.
  std::vector<PointMass> point_masses(const Value& v, double length) const;
  std::vector<JointSpec> joints(const Value& v, std::size_t count) const;
  PayloadSpec payload(const Value& v) const;
  Eigen::Vector2d gravity(const Value& v) const;
  InitialSpec initial(const Value* v, std::size_t joints, std::size_t modes) const;
  InputSpec input(const Value& v, const std::vector<JointSpec>& joints) const;
  ControllerSpec regulator(const Map& map, ControllerSpec spec, std::size_t joints, std::size_t states) const;
  ControllerSpec nested_loop(const Map& map, ControllerSpec spec, std::size_t joints, std::size_t states,
                             const std::vector<std::string>& channels) const;
  ControllerSpec rig_feedback(const Map& map, ControllerSpec spec, std::size_t joints,
                              const std::vector<std::string>& channels) const;
  ControllerSpec controller(const Value& v, std::size_t joints, std::size_t states,
                            const std::vector<std::string>& channels) const;
  //! A list of poles: numbers (real) or [re, im] (the pair re ± j im); `count` in all.
  std::vector<std::complex<double>> poles(const Value& v, std::size_t count) const;
  std::vector<SensorSpec> sensors(const Value& v, const std::vector<LinkSpec>& links) const;
  SimulationOptions simulate(const Value& v, std::size_t joints, const std::vector<std::string>& channels) const;
  OutputSpec output(const Value& v, const InputSpec& input) const;
  ContactSpec contact(const Value& v, std::size_t joints) const;
  TrajectorySpec trajectory(const Value& v, const std::vector<LinkSpec>& links) const;

  //! Reads `a` (a single value) or the product of `b` and `c`; one spelling only, never both.
  double product_or_value(const Map& map, const std::string& a, const std::string& b, const std::string& c,
                          const std::string& expected) const;

  std::string origin_;
  fs::path base_dir_;
};

void Parser::fail(const YAML::Mark& mark, const std::string& path, const std::string& what) const {
  const int line = mark.is_null() || mark.line < 0 ? 1 : mark.line + 1;
  const int column = mark.is_null() || mark.column < 0 ? 1 : mark.column + 1;
  std::string message = origin_ + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + path +
                        ": " + what;
  // The contract is one line; a newline could only come from the file name or a quoted value.
  std::replace(message.begin(), message.end(), '\n', ' ');
  std::replace(message.begin(), message.end(), '\r', ' ');
  throw InputError(message);
}

Parser::Map::Map(const Parser& parser, const Value& value, std::vector<std::string> allowed,
                 const std::vector<std::pair<std::string, std::string>>& unavailable)
    : parser_(parser), self_(value) {
  if (!value.node.IsMap()) {
    parser.fail(value, "expected a map of " + join(allowed, ", ") + ", got " + describe(value.node));
  }
  for (auto it = value.node.begin(); it != value.node.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar()) parser.fail(key.Mark(), value.path, "expected a plain key name, got " + describe(key));
    const std::string name = key.Scalar();
    const std::string path = child_path(value.path, name);
    for (const auto& [gone, why] : unavailable) {
      if (name == gone) parser.fail(key.Mark(), path, why);
    }
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      std::string what = "unknown key";
      std::string best;
      std::size_t best_distance = 3;  // suggest only close misspellings
      for (const std::string& candidate : allowed) {
        const std::size_t d = edit_distance(lower(name), candidate);
        if (d < best_distance && d < candidate.size()) best = candidate, best_distance = d;
      }
      if (!best.empty()) what += "; did you mean '" + best + "'?";
      parser.fail(key.Mark(), path, what + " (allowed here: " + join(allowed, ", ") + ")");
    }
    for (const auto& [seen, entry] : entries_) {
      if (seen == name) {
        parser.fail(key.Mark(), path,
                    "duplicate key (first given at line " + std::to_string(entry.mark.line + 1) + ")");
      }
    }
    const YAML::Node node = it->second;
    // An empty value has no position of its own worth showing (yaml-cpp puts it at the next token), and
    // a block list or map starts on the line after its key: messages about either point at the key.
    const bool own_mark = !node.IsNull() && node.Mark().line <= key.Mark().line;
    entries_.push_back({name, Value{node, path, own_mark ? node.Mark() : key.Mark()}});
    key_marks_.push_back(key.Mark());
  }
}

const Value* Parser::Map::find(const std::string& key) const {
  for (const auto& [name, entry] : entries_) {
    if (name == key) return &entry;
  }
  return nullptr;
}

const Value& Parser::Map::require(const std::string& key, const std::string& expected) const {
  if (const Value* v = find(key)) return *v;
  parser_.fail(self_.mark, child_path(self_.path, key), "missing required key (" + expected + ")");
}

void Parser::Map::only(const std::vector<std::string>& keys, const std::string& variant) const {
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const std::string& name = entries_[i].first;
    if (std::find(keys.begin(), keys.end(), name) == keys.end()) {
      parser_.fail(key_marks_[i], entries_[i].second.path,
                   "does not apply to " + variant + " (keys allowed there: " + join(keys, ", ") + ")");
    }
  }
}

double Parser::real(const Value& v) const {
  const YAML::Node& n = v.node;
  const std::string& tag = n.IsScalar() ? n.Tag() : std::string();
  const bool numeric_tag = tag == "?" || tag == "tag:yaml.org,2002:float" || tag == "tag:yaml.org,2002:int";
  if (!n.IsScalar() || !numeric_tag) fail(v, "expected a number, got " + describe(n));
  const std::string& s = n.Scalar();
  switch (classify_number(s)) {
    case NumberText::NonFinite: fail(v, "must be a finite number, got " + shown(s));
    case NumberText::Other: fail(v, "expected a number, got " + describe(n));
    case NumberText::Integer:
    case NumberText::Decimal: break;
  }
  const ParsedReal r = parse_real(s);
  if (r.status != NumberStatus::Ok) fail(v, "must be a finite number within the range of a double, got " + shown(s));
  return r.value;
}

double Parser::positive(const Value& v) const {
  const double x = real(v);
  if (!(x > 0.0)) fail(v, "must be > 0, got " + shown(v.node.Scalar()));
  return x;
}

double Parser::nonnegative(const Value& v) const {
  const double x = real(v);
  if (x < 0.0) fail(v, "must be >= 0, got " + shown(v.node.Scalar()));
  return x;
}

double Parser::fraction(const Value& v) const {
  const double x = real(v);
  if (x < 0.0 || x >= 1.0) fail(v, "must be >= 0 and < 1, got " + shown(v.node.Scalar()));
  return x;
}

long Parser::integer(const Value& v) const {
  const YAML::Node& n = v.node;
  const bool numeric_tag = n.IsScalar() && (n.Tag() == "?" || n.Tag() == "tag:yaml.org,2002:int");
  if (!numeric_tag) fail(v, "expected an integer, got " + describe(n));
  const std::string& s = n.Scalar();
  const NumberText kind = classify_number(s);
  if (kind != NumberText::Integer) {
    fail(v, std::string("must be an integer, got ") + (kind == NumberText::Other ? describe(n) : shown(s)));
  }
  const ParsedInteger r = parse_integer(s);
  if (r.status != NumberStatus::Ok) fail(v, "integer out of range, got " + shown(s));
  return r.value;
}

bool Parser::boolean(const Value& v) const {
  const YAML::Node& n = v.node;
  // Only the two YAML 1.2 spellings: yes/no/on/off are too easy to misread (and quoted text is text).
  if (n.IsScalar() && (n.Tag() == "?" || n.Tag() == "tag:yaml.org,2002:bool")) {
    if (n.Scalar() == "true") return true;
    if (n.Scalar() == "false") return false;
  }
  fail(v, "expected true or false, got " + describe(n));
}

std::string Parser::text(const Value& v) const {
  if (!v.node.IsScalar()) fail(v, "expected a string, got " + describe(v.node));
  if (v.node.Scalar().empty()) fail(v, "must not be empty");
  return v.node.Scalar();
}

std::vector<Value> Parser::list(const Value& v) const {
  if (!v.node.IsSequence()) fail(v, "expected a list, got " + describe(v.node));
  std::vector<Value> out;
  std::size_t i = 0;
  for (auto it = v.node.begin(); it != v.node.end(); ++it, ++i) {
    const YAML::Node item = *it;
    out.push_back(Value{item, index_path(v.path, i), item.IsNull() ? v.mark : item.Mark()});
  }
  return out;
}

std::vector<Value> Parser::items(const Value& v, std::size_t size, const std::string& per) const {
  const std::string expected = std::to_string(size) + (size == 1 ? " value" : " values") + " (" + per + ")";
  if (v.node.IsScalar() && size == 1) return {v};
  if (!v.node.IsSequence()) {
    fail(v, "expected a list of " + expected + ", got " +
                (v.node.IsScalar() ? "a single value " + describe(v.node) : describe(v.node)));
  }
  std::vector<Value> out = list(v);
  if (out.size() != size) fail(v, "expected " + expected + ", got " + std::to_string(out.size()));
  return out;
}

std::vector<double> Parser::reals(const Value& v, std::size_t size, const std::string& per, bool nonneg) const {
  std::vector<double> out;
  for (const Value& item : items(v, size, per)) out.push_back(nonneg ? nonnegative(item) : real(item));
  return out;
}

template <class E>
E Parser::choice(const Value& v, const std::vector<std::pair<std::string, E>>& options,
                 const std::vector<std::pair<std::string, std::string>>& unavailable) const {
  std::vector<std::string> names;
  for (const auto& option : options) names.push_back(option.first);
  const std::string expected = "one of " + join(names, " | ");
  if (!v.node.IsScalar()) fail(v, "expected " + expected + ", got " + describe(v.node));
  for (const auto& [name, value] : options) {
    if (v.node.Scalar() == name) return value;
  }
  for (const auto& [name, why] : unavailable) {
    if (v.node.Scalar() == name) fail(v, why + "; expected " + expected);
  }
  fail(v, "expected " + expected + ", got " + describe(v.node));
}

double Parser::product_or_value(const Map& map, const std::string& a, const std::string& b, const std::string& c,
                                const std::string& expected) const {
  const Value* va = map.find(a);
  const Value* vb = map.find(b);
  const Value* vc = map.find(c);
  if (va && (vb || vc)) {
    // Point at the spelling that comes second in the file: that is where the conflict shows.
    const Value* alternative = vb && (!vc || vb->mark.pos < vc->mark.pos) ? vb : vc;
    const Value* second = alternative->mark.pos > va->mark.pos ? alternative : va;
    fail(*second, "give either " + a + " or " + b + " and " + c + ", not both");
  }
  if (va) return positive(*va);
  if (!vb && !vc) {
    fail(map.self().mark, child_path(map.self().path, a),
         "missing required key (" + expected + "; or give " + b + " and " + c + ")");
  }
  if (!vb) fail(map.self().mark, child_path(map.self().path, b), "missing required key (" + c + " needs " + b + ")");
  if (!vc) fail(map.self().mark, child_path(map.self().path, c), "missing required key (" + b + " needs " + c + ")");
  return positive(*vb) * positive(*vc);
}

std::vector<LinkSection> Parser::link_sections(const Value& v, double length) const {
  const std::vector<Value> entries = list(v);
  if (entries.empty()) fail(v, "expected at least one section {start, end, linear_density, flexural_rigidity}, got an empty list");
  const double tol = 1e-9 * length;  // ends written with the same digits are equal; this only absorbs rounding
  const std::string cover = "sections must cover the link [0, " + format_number(length) + "] contiguously, in order";
  std::vector<LinkSection> out;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Map map(*this, entries[i],
                  {"start", "end", "linear_density", "density", "area", "flexural_rigidity", "youngs_modulus",
                   "area_moment"});
    LinkSection s;
    const Value& start = map.require("start", "where the section begins, in m from the joint");
    const Value& end = map.require("end", "where the section ends, in m from the joint");
    s.start = real(start);
    s.end = real(end);
    if (!(s.end > s.start)) fail(end, "must be > start (" + shown(start.node.Scalar()) + "), got " + shown(end.node.Scalar()));
    const double previous_end = i == 0 ? 0.0 : out.back().end;
    const std::string previous =
        i == 0 ? "the joint (x = 0)" : index_path("sections", i - 1) + " (ends at " + format_number(previous_end) + ")";
    const double gap = s.start - previous_end;
    if (gap > tol) {
      fail(start, "gap of " + format_number(gap) + " m between " + previous + " and this section (starts at " +
                      shown(start.node.Scalar()) + "); " + cover);
    }
    if (gap < -tol) {
      fail(start, i == 0 ? "must be 0 (the joint), got " + shown(start.node.Scalar()) + "; " + cover
                         : "overlaps " + previous + " by " + format_number(-gap) + " m; " + cover);
    }
    if (s.end > length + tol) {
      fail(end, "lies " + format_number(s.end - length) + " m beyond the end of the link (length " + format_number(length) + ")");
    }
    if (i + 1 == entries.size() && s.end < length - tol) {
      fail(end, "the last section ends " + format_number(length - s.end) + " m short of the tip (length " + format_number(length) +
                    "); " + cover);
    }
    s.start = previous_end;  // snap: exactly contiguous from here on
    if (i + 1 == entries.size()) s.end = length;
    s.linear_density = product_or_value(map, "linear_density", "density", "area", "mass per length in kg/m");
    s.flexural_rigidity = product_or_value(map, "flexural_rigidity", "youngs_modulus", "area_moment", "EI in N m^2");
    out.push_back(s);
  }
  return out;
}

std::vector<PointMass> Parser::point_masses(const Value& v, double length) const {
  const std::vector<Value> entries = list(v);
  if (entries.empty()) fail(v, "expected at least one point mass {position, mass}, got an empty list");
  std::vector<PointMass> out;
  for (const Value& entry : entries) {
    const Map map(*this, entry, {"position", "mass"});
    PointMass pm;
    const Value& position = map.require("position", "distance from the joint in m");
    pm.position = real(position);
    if (!(pm.position > 0.0) || pm.position > length) {
      fail(position, "must lie on the link, 0 < x <= " + format_number(length) + " m, got " + shown(position.node.Scalar()));
    }
    if (!out.empty() && !(pm.position > out.back().position)) {
      fail(position, "must be greater than the previous point mass's position (" + format_number(out.back().position) +
                         " m): positions increase along the link, got " + shown(position.node.Scalar()));
    }
    pm.mass = positive(map.require("mass", "in kg"));
    out.push_back(pm);
  }
  return out;
}

LinkSpec Parser::link(const Value& v) const {
  const Map map(*this, v,
                {"length", "linear_density", "density", "area", "flexural_rigidity", "youngs_modulus",
                 "area_moment", "hub", "modes", "sections", "point_masses"});
  LinkSpec spec;
  spec.length = positive(map.require("length", "the link length in m"));
  // The basis decides which of the other keys a link needs, so it is read first.
  const Map modes(*this, map.require("modes", "a map {basis, count, damping_ratio}"),
                  {"basis", "count", "damping_ratio", "elements", "functions"});
  const std::string bases = "constrained | unconstrained | pinned_pinned | pinned_free | polynomial | fem | lumped";
  spec.modes.basis = choice<BasisKind>(modes.require("basis", bases),
                                       {{"constrained", BasisKind::Constrained},
                                        {"unconstrained", BasisKind::Unconstrained},
                                        {"pinned_pinned", BasisKind::PinnedPinned},
                                        {"pinned_free", BasisKind::PinnedFree},
                                        {"polynomial", BasisKind::Polynomial},
                                        {"fem", BasisKind::Fem},
                                        {"lumped", BasisKind::Lumped}});
  const BasisKind kind = spec.modes.basis;
  const std::string basis = std::string("basis ") + to_string(kind);
  const Value* sections = map.find("sections");
  const Value* masses = map.find("point_masses");
  if (sections && kind != BasisKind::Fem && kind != BasisKind::Polynomial) {
    fail(*sections, "sections (a non-uniform link) need basis fem or polynomial; this link has " + basis);
  }
  if (masses && kind != BasisKind::Lumped) {
    fail(*masses, "point masses need basis lumped; this link has " + basis);
  }
  if (!masses && kind == BasisKind::Lumped) {
    fail(map.self().mark, child_path(v.path, "point_masses"),
         "missing required key (a lumped link carries its mass as a list of {position, mass})");
  }
  if (sections) {
    for (const char* key : {"linear_density", "density", "area", "flexural_rigidity", "youngs_modulus", "area_moment"}) {
      if (const Value* x = map.find(key)) {
        fail(*x, "not used when sections are given: each section carries its own linear_density and flexural_rigidity");
      }
    }
    spec.sections = link_sections(*sections, spec.length);
  } else if (kind == BasisKind::Lumped) {
    if (const Value* rho = map.find("linear_density")) {
      if (nonnegative(*rho) != 0.0) {
        fail(*rho, "must be 0 for a lumped link (the beam between the point masses is massless), got " +
                       shown(rho->node.Scalar()));
      }
    }
    for (const char* key : {"density", "area"}) {
      if (const Value* x = map.find(key)) {
        fail(*x, "does not apply to a lumped link: its beam is massless and its mass is given as point_masses");
      }
    }
    spec.flexural_rigidity =
        product_or_value(map, "flexural_rigidity", "youngs_modulus", "area_moment", "EI in N m^2");
  } else {
    spec.linear_density = product_or_value(map, "linear_density", "density", "area", "mass per length in kg/m");
    spec.flexural_rigidity =
        product_or_value(map, "flexural_rigidity", "youngs_modulus", "area_moment", "EI in N m^2");
  }
  if (const Value* hub = map.find("hub")) {
    const Map h(*this, *hub, {"mass", "inertia"});
    if (const Value* m = h.find("mass")) spec.hub.mass = nonnegative(*m);
    if (const Value* i = h.find("inertia")) spec.hub.inertia = nonnegative(*i);
  }
  if (masses) spec.point_masses = point_masses(*masses, spec.length);

  const Value& count = modes.require("count", "the number of modes, 1 to " + std::to_string(kMaxModes));
  const long n = integer(count);
  if (n < 1 || n > kMaxModes) {
    fail(count, "must be between 1 and " + std::to_string(kMaxModes) + ", got " + shown(count.node.Scalar()));
  }
  spec.modes.count = static_cast<int>(n);
  // Basis-specific sizes, and what each basis can carry.
  const Value* elements = modes.find("elements");
  const Value* functions = modes.find("functions");
  if (elements && kind != BasisKind::Fem) fail(*elements, "only applies to basis fem; this link has " + basis);
  if (functions && kind != BasisKind::Polynomial) {
    fail(*functions, "only applies to basis polynomial; this link has " + basis);
  }
  if (kind == BasisKind::Fem) {
    spec.elements = kDefaultElements;
    if (elements) {
      const long e = integer(*elements);
      if (e < 1 || e > kMaxElements) {
        fail(*elements, "must be between 1 and " + std::to_string(kMaxElements) + ", got " + shown(elements->node.Scalar()));
      }
      spec.elements = static_cast<int>(e);
    }
    const long most = 2L * spec.elements - 1;
    if (n > most) {
      fail(count, "must be <= 2*elements - 1 = " + std::to_string(most) + " for a fem basis with " +
                      std::to_string(spec.elements) + (elements ? "" : " (default)") + " elements, got " +
                      shown(count.node.Scalar()) + "; raise modes.elements");
    }
  }
  if (kind == BasisKind::Polynomial) {
    spec.functions = static_cast<int>(n) + 4;
    if (functions) {
      const long f = integer(*functions);
      if (f < 1 || f > kMaxFunctions) {
        fail(*functions, "must be between 1 and " + std::to_string(kMaxFunctions) + ", got " +
                             shown(functions->node.Scalar()));
      }
      spec.functions = static_cast<int>(f);
    }
    if (n > spec.functions) {
      fail(count, "must be <= functions = " + std::to_string(spec.functions) + " for a polynomial basis, got " +
                      shown(count.node.Scalar()) + "; raise modes.functions");
    }
  }
  if (kind == BasisKind::Lumped && static_cast<std::size_t>(n) != spec.point_masses.size()) {
    fail(count, "must equal the number of point masses for a lumped link (one mode per mass): " +
                    std::to_string(spec.point_masses.size()) + " point masses, got " + shown(count.node.Scalar()));
  }
  spec.modes.damping_ratio.assign(static_cast<std::size_t>(n), 0.0);
  if (const Value* zeta = modes.find("damping_ratio")) {
    if (zeta->node.IsScalar()) {  // one ratio for every mode
      spec.modes.damping_ratio.assign(static_cast<std::size_t>(n), fraction(*zeta));
    } else {
      std::size_t j = 0;
      for (const Value& item : items(*zeta, static_cast<std::size_t>(n), "one per mode, or a single value")) {
        spec.modes.damping_ratio[j++] = fraction(item);
      }
    }
  }
  return spec;
}

std::vector<JointSpec> Parser::joints(const Value& v, std::size_t count) const {
  const std::vector<Value> entries = list(v);
  if (entries.size() != count) {
    fail(v, "expected " + std::to_string(count) + " joints (one per link), got " + std::to_string(entries.size()));
  }
  std::vector<JointSpec> out;
  for (const Value& entry : entries) {
    const Map joint(*this, entry, {"friction", "actuator", "motor"});
    JointSpec spec;
    if (const Value* f = joint.find("friction")) {
      const Map friction(*this, *f, {"viscous", "coulomb", "coulomb_velocity", "stiction", "stribeck_velocity"});
      if (const Value* x = friction.find("viscous")) spec.friction.viscous = nonnegative(*x);
      if (const Value* x = friction.find("coulomb")) spec.friction.coulomb = nonnegative(*x);
      if (const Value* x = friction.find("coulomb_velocity")) spec.friction.coulomb_velocity = positive(*x);
      if (const Value* x = friction.find("stiction")) spec.friction.stiction = nonnegative(*x);
      if (const Value* x = friction.find("stribeck_velocity")) spec.friction.stribeck_velocity = positive(*x);
    }
    if (const Value* a = joint.find("actuator")) {
      const Map act(*this, *a, {"delay", "lag", "dead_zone", "joint_stiffness", "motor_inertia", "backlash"});
      ActuatorSpec& x = spec.actuator;
      if (const Value* v = act.find("delay")) x.delay = nonnegative(*v);
      if (const Value* v = act.find("lag")) x.lag = nonnegative(*v);
      if (const Value* v = act.find("dead_zone")) {  // w, or [above, below] for an asymmetric band
        if (v->node.IsSequence()) {
          const std::vector<double> w = reals(*v, 2, "the widths above and below zero", true);
          x.dead_zone = w[0], x.dead_zone_negative = w[1];
        } else {
          x.dead_zone = nonnegative(*v);
        }
      }
      if (const Value* v = act.find("joint_stiffness")) x.joint_stiffness = nonnegative(*v);
      if (const Value* v = act.find("motor_inertia")) x.motor_inertia = nonnegative(*v);
      if (const Value* v = act.find("backlash")) x.backlash = nonnegative(*v);
      if (x.joint_stiffness > 0.0 && !(x.motor_inertia > 0.0))
        fail(act.find("motor_inertia") ? *act.find("motor_inertia") : *a,
             "a compliant joint (joint_stiffness > 0) needs motor_inertia > 0 in kg m^2");
      if (x.backlash > 0.0 && !(x.joint_stiffness > 0.0))
        fail(*act.find("backlash"), "backlash is the gap of the gearbox spring: give joint_stiffness and motor_inertia too");
    }
    if (const Value* m = joint.find("motor")) {
      const Map mo(*this, *m, {"torque_constant", "back_emf", "resistance", "inductance", "gear_ratio", "efficiency",
                               "rotor_inertia", "current_limit", "voltage_limit", "current_lag", "command"});
      MotorSpec& x = spec.motor;
      x.torque_constant = positive(mo.require("torque_constant", "K_t in N m/A"));
      x.back_emf = x.torque_constant;  // SI: K_e = K_t for an ideal motor
      if (const Value* v = mo.find("command"))
        x.command = choice<MotorCommand>(*v, {{"current", MotorCommand::Current}, {"voltage", MotorCommand::Voltage}});
      if (const Value* v = mo.find("back_emf")) x.back_emf = nonnegative(*v);
      if (const Value* v = mo.find("gear_ratio")) x.gear_ratio = positive(*v);
      if (const Value* v = mo.find("efficiency")) {
        x.efficiency = positive(*v);
        if (x.efficiency > 1.0) fail(*v, "the gearbox efficiency must be in (0, 1], got " + shown(v->node.Scalar()));
      }
      if (const Value* v = mo.find("rotor_inertia")) x.rotor_inertia = nonnegative(*v);
      if (const Value* v = mo.find("current_limit")) x.current_limit = positive(*v);
      if (const Value* v = mo.find("voltage_limit")) x.voltage_limit = positive(*v);
      const bool voltage = x.command == MotorCommand::Voltage;
      if (const Value* v = mo.find("resistance")) x.resistance = positive(*v);
      else if (voltage) fail(*m, "a voltage drive needs the armature resistance (resistance: R in ohm)");
      if (const Value* v = mo.find("inductance")) {
        if (!voltage) fail(*v, "the armature inductance matters for a voltage drive only (command: voltage); a current drive's loop lag is current_lag");
        x.inductance = nonnegative(*v);
      }
      if (const Value* v = mo.find("current_lag")) {
        if (voltage) fail(*v, "current_lag is a current drive's loop lag (command: current); a voltage drive has the inductance");
        x.current_lag = nonnegative(*v);
      }
      if (const Value* v = mo.find("voltage_limit"); v && !voltage) fail(*v, "goes with command: voltage (a current drive has current_limit)");
      if (const ActuatorSpec& a = spec.actuator; a.delay > 0.0 || a.lag > 0.0 || a.joint_stiffness > 0.0)
        fail(*m, "a motor and an actuator delay, lag or joint spring on one joint are not modelled together (a current drive's "
                 "loop lag is motor.current_lag; the amplifier's dead band is actuator.dead_zone, in the command's unit)");
    }
    out.push_back(spec);
  }
  return out;
}

PayloadSpec Parser::payload(const Value& v) const {
  const Map map(*this, v, {"mass", "inertia"});
  PayloadSpec spec;
  if (const Value* m = map.find("mass")) spec.mass = nonnegative(*m);
  if (const Value* i = map.find("inertia")) spec.inertia = nonnegative(*i);
  return spec;
}

Eigen::Vector2d Parser::gravity(const Value& v) const {
  if (!v.node.IsSequence()) fail(v, "expected a list [gx, gy] in m/s^2, got " + describe(v.node));
  const std::vector<double> g = reals(v, 2, "[gx, gy] in m/s^2", false);
  return Eigen::Vector2d(g[0], g[1]);
}

InitialSpec Parser::initial(const Value* v, std::size_t joints, std::size_t modes) const {
  InitialSpec spec;
  spec.theta.assign(joints, 0.0);
  spec.theta_dot.assign(joints, 0.0);
  spec.delta.assign(modes, 0.0);
  spec.delta_dot.assign(modes, 0.0);
  if (!v) return spec;
  const Map map(*this, *v, {"theta", "theta_dot", "delta", "delta_dot"});
  if (const Value* x = map.find("theta")) spec.theta = reals(*x, joints, "one per joint", false);
  if (const Value* x = map.find("theta_dot")) spec.theta_dot = reals(*x, joints, "one per joint", false);
  const std::string per_mode = "one per mode, all links' modes in the order of q";
  if (const Value* x = map.find("delta")) spec.delta = reals(*x, modes, per_mode, false);
  if (const Value* x = map.find("delta_dot")) spec.delta_dot = reals(*x, modes, per_mode, false);
  return spec;
}

InputSpec Parser::input(const Value& v, const std::vector<JointSpec>& joint_specs) const {
  const std::size_t joints = joint_specs.size();
  const Map map(*this, v, {"type", "file", "column", "interpolation", "amplitude", "start", "duration", "quantity"});
  InputSpec spec;
  // what the values are: each joint takes its drive's command (a torque, or its motor's current or voltage)
  const auto command_of = [](const JointSpec& j) {
    return !j.motor.active() ? std::string("torque") : j.motor.command == MotorCommand::Current ? "current" : "voltage";
  };
  if (const Value* q = map.find("quantity")) {
    const std::string want = text(*q);
    choice<int>(*q, {{"torque", 0}, {"current", 1}, {"voltage", 2}});
    for (std::size_t j = 0; j < joints; ++j)
      if (command_of(joint_specs[j]) != want)
        fail(*q, want + " needs " + (want == "torque" ? std::string("no motor") : "a motor with command: " + want) + " on joint " +
                     std::to_string(j + 1) + " (joints[" + std::to_string(j) + "] takes a " + command_of(joint_specs[j]) + ")");
  }
  if (const Value* type = map.find("type")) {
    spec.kind = choice<InputKind>(*type, {{"step", InputKind::Step}, {"pulse", InputKind::Pulse},
                                          {"file", InputKind::File}});
  } else if (map.find("file")) {
    spec.kind = InputKind::File;
  } else {
    fail(map.self().mark, child_path(v.path, "type"),
         "missing required key (step | pulse | file; or give file: for a recorded torque)");
  }
  const std::string per_joint = "one per joint";
  switch (spec.kind) {
    case InputKind::Step:
    case InputKind::Pulse: {
      const bool pulse = spec.kind == InputKind::Pulse;
      if (pulse) {
        map.only({"type", "amplitude", "start", "duration", "quantity"}, "a pulse input");
      } else {
        map.only({"type", "amplitude", "start", "quantity"}, "a step input");
      }
      spec.amplitude = reals(map.require("amplitude", "torque in N m (a motor's current in A or voltage in V), " + per_joint), joints, per_joint, false);
      if (const Value* start = map.find("start")) spec.start = nonnegative(*start);
      if (pulse) spec.duration = positive(map.require("duration", "pulse length in s"));
      break;
    }
    case InputKind::File: {
      map.only({"type", "file", "column", "interpolation", "quantity"}, "a file input");
      const Value& file = map.require("file", "CSV file with the recorded torque");
      const std::string name = text(file);
      const fs::path resolved = resolve(base_dir_, name);
      std::error_code ec;
      if (!fs::is_regular_file(resolved, ec)) {
        const bool exists = fs::exists(resolved, ec);
        const std::string looked = resolved.string() == name ? "" : " (looked for '" + shown(resolved.string(), 200) + "')";
      fail(file, (exists ? "is not a regular file: '" : "no such file: '") + shown(name, 200) + "'" + looked);
      }
      spec.file = resolved.string();
      const Value& column = map.require("column", "the CSV column name, or a list of names " + per_joint);
      for (const Value& item : items(column, joints, per_joint)) spec.columns.push_back(text(item));
      if (const Value* interpolation = map.find("interpolation")) {
        spec.interpolation = choice<Interpolation>(
            *interpolation, {{"zoh", Interpolation::Zoh}, {"linear", Interpolation::Linear}});
      }
      break;
    }
    case InputKind::None:
    case InputKind::Function: break;  // not a scenario spelling
  }
  return spec;
}

TrajectorySpec Parser::trajectory(const Value& v, const std::vector<LinkSpec>& links) const {
  const Map map(*this, v,
                {"type", "displacement", "duration", "tau_max", "start_fraction", "mid_fraction", "modes", "shaper",
                 "command", "tolerance", "objective", "intervals", "solver", "hessian", "acceleration", "snap"});
  TrajectorySpec spec;
  const Value& type = map.require(
      "type", "polynomial, smooth_bang_bang, input_shaped, frequency_inversion, optimal or wiener_feedforward");
  const std::string name = text(type);
  spec.kind = choice<TrajectoryKind>(type, {{"polynomial", TrajectoryKind::Polynomial},
                                            {"smooth_bang_bang", TrajectoryKind::SmoothBangBang},
                                            {"input_shaped", TrajectoryKind::InputShaped},
                                            {"frequency_inversion", TrajectoryKind::FrequencyInversion},
                                            {"optimal", TrajectoryKind::Optimal},
                                            {"wiener_feedforward", TrajectoryKind::WienerFeedforward}});
  if (links.size() != 1) fail(v, "trajectory planning is for one-link arms in this version of flexlink");
  if (spec.kind == TrajectoryKind::InputShaped)
    map.only({"type", "displacement", "duration", "shaper", "command", "modes", "tolerance"}, "an input_shaped trajectory");
  if (spec.kind == TrajectoryKind::FrequencyInversion)
    map.only({"type", "displacement", "duration"}, "a frequency_inversion trajectory (it inverts the link's full modal model)");
  if (spec.kind == TrajectoryKind::Optimal)
    map.only({"type", "displacement", "objective", "tau_max", "duration", "intervals", "solver", "hessian"},
             "an optimal trajectory (it plans on the link's full model)");
  if (spec.kind == TrajectoryKind::WienerFeedforward)
    map.only({"type", "displacement", "acceleration", "snap"},
             "a wiener_feedforward trajectory (Feliu's quasi-parabolic tip profile, seed 002 sect. 4.1)");
  if (spec.kind == TrajectoryKind::Polynomial || spec.kind == TrajectoryKind::SmoothBangBang)
    map.only({"type", "displacement", "duration", "tau_max", "start_fraction", "mid_fraction", "modes"},
             "a " + name + " trajectory");
  const Value& disp = map.require("displacement", "the rest-to-rest displacement Δθ in rad, one per joint");
  spec.displacement = reals(disp, links.size(), "one per joint", false);
  for (double d : spec.displacement)
    if (d == 0.0) fail(disp, "must be non-zero (a rest-to-rest motion has to go somewhere)");
  const Value* duration = map.find("duration");
  const Value* tau = map.find("tau_max");
  if (spec.kind == TrajectoryKind::Polynomial) {
    if (tau) fail(*tau, "goes with smooth_bang_bang (case (b)); a polynomial plan takes a duration");
    spec.duration = positive(map.require("duration", "the motion time T in s"));
  } else if (spec.kind == TrajectoryKind::SmoothBangBang) {
    if (duration && tau) fail(*tau, "give duration (case (a)) or tau_max (case (b)), not both");
    if (!duration && !tau) fail(v, "smooth_bang_bang needs duration (case (a)) or tau_max (case (b))");
    if (duration) spec.duration = positive(*duration);
    if (tau) spec.tau_max = positive(*tau);
  } else if (spec.kind == TrajectoryKind::InputShaped) {
    spec.duration = positive(map.require("duration", "the duration T of the rigid command in s (the shaper adds its length)"));
  } else if (spec.kind == TrajectoryKind::Optimal) {
    spec.objective = choice<OptimalObjective>(map.require("objective", "minimum_time, minimum_peak or minimum_energy"),
                                              {{"minimum_time", OptimalObjective::MinimumTime},
                                               {"minimum_peak", OptimalObjective::MinimumPeak},
                                               {"minimum_energy", OptimalObjective::MinimumEnergy}});
    if (spec.objective == OptimalObjective::MinimumTime) {
      if (duration) fail(*duration, "minimum_time finds the duration: give tau_max only");
      spec.tau_max = positive(map.require("tau_max", "the torque bound |tau| <= tau_max in N m (minimum_time)"));
    } else {
      spec.duration = positive(map.require("duration", "the motion time T in s"));
      if (tau) spec.tau_max = positive(*tau);  // an optional bound |τ| ≤ τ_max
    }
    if (const Value* n = map.find("intervals")) {
      const long k = integer(*n);
      if (k < 2 || k > 20000) fail(*n, "the number of shooting intervals must be in [2, 20000], got " + std::to_string(k));
      spec.intervals = static_cast<int>(k);
    }
    if (const Value* sv = map.find("solver")) {
      spec.solver = choice<OptimalSolver>(*sv, {{"ipopt", OptimalSolver::Ipopt},
                                                {"nlopt_slsqp", OptimalSolver::NloptSlsqp},
                                                {"nlopt_mma", OptimalSolver::NloptMma}});
      if (spec.solver == OptimalSolver::NloptMma && spec.objective != OptimalObjective::MinimumEnergy)
        fail(*sv, "nlopt_mma takes objective minimum_energy only (MMA on the linear programme of minimum_peak and "
                  "minimum_time takes minutes); use ipopt or nlopt_slsqp");
    }
    if (const Value* hv = map.find("hessian")) {
      spec.hessian = choice<HessianKind>(*hv, {{"exact", HessianKind::Exact}, {"quasi_newton", HessianKind::QuasiNewton}});
      if (spec.solver != OptimalSolver::Ipopt)
        fail(*hv, "goes with solver: ipopt (SLSQP and MMA build their own approximations)");
    }
  } else if (spec.kind == TrajectoryKind::WienerFeedforward) {
    spec.acceleration = positive(map.require("acceleration", "the tip profile's acceleration level A in rad/s^2"));
    spec.snap = positive(map.require("snap", "the tip profile's fourth derivative C in rad/s^4 (A changes in 2 sqrt(A/C))"));
  } else {
    spec.duration = positive(map.require("duration", "the motion time T of the tip in s"));
  }
  if (spec.kind == TrajectoryKind::InputShaped) {
    spec.shaper = choice<ShaperKind>(map.require("shaper", "zv, zvd or ei"),
                                     {{"zv", ShaperKind::ZV}, {"zvd", ShaperKind::ZVD}, {"ei", ShaperKind::EI}});
    if (const Value* c = map.find("command"))
      spec.command = choice<RigidCommandKind>(
          *c, {{"bang_bang", RigidCommandKind::BangBang}, {"trapezoid", RigidCommandKind::Trapezoid}});
    if (const Value* tol = map.find("tolerance")) {
      if (spec.shaper != ShaperKind::EI) fail(*tol, "goes with shaper: ei only (the EI vibration tolerance V)");
      spec.tolerance = positive(*tol);
      if (!(spec.tolerance < 1.0))
        fail(*tol, "the EI vibration tolerance must be in (0, 1) (a fraction: 0.05 is 5 %), got " + shown(tol->node.Scalar()));
    }
  }
  const Value* ts = map.find("start_fraction");
  const Value* tm = map.find("mid_fraction");
  if (spec.kind == TrajectoryKind::Polynomial && (ts || tm)) fail(ts ? *ts : *tm, "goes with smooth_bang_bang only");
  if (ts) spec.start_fraction = positive(*ts);
  if (tm) spec.mid_fraction = positive(*tm);
  if (!(spec.start_fraction + 0.5 * spec.mid_fraction < 0.5)) {
    std::ostringstream o;
    o << "start_fraction + mid_fraction/2 must be < 0.5, got " << spec.start_fraction << " + " << spec.mid_fraction << "/2";
    fail(ts ? *ts : (tm ? *tm : v), o.str());
  }
  if (const Value* m = map.find("modes")) {
    const long n = integer(*m);
    if (n < 1 || n > links[0].modes.count) {
      fail(*m, "the planner's mode count must be in [1, " + std::to_string(links[0].modes.count) +
                   "] (the link's modes.count), got " + std::to_string(n));
    }
    spec.modes = static_cast<int>(n);
  }
  return spec;
}

ControllerSpec Parser::controller(const Value& v, std::size_t joints, std::size_t states,
                                  const std::vector<std::string>& channels) const {
  const Map map(*this, v, {"type", "kp", "kd", "setpoint", "rate", "gravity_compensation", "derivative", "design", "q", "r",
                           "poles", "pure_damping", "decentralised", "observer", "reference", "output", "gains", "tip",
                           "elbow", "fast_poles", "fast_damping", "fast_rate", "degree", "feedback", "masses", "profile",
                           "motor_step", "outer_every", "bandwidth", "damping", "coulomb", "coulomb_velocity", "coupling",
                           "feedforward", "payload", "gains_per_joint", "deflection", "filter", "force", "force_gain",
                           "force_start", "fast", "fast_filter", "fast_design", "fast_model", "position_feedback"});
  ControllerSpec spec;
  spec.kind = choice<ControllerKind>(map.require("type", "joint_pd | state_feedback | inversion | inversion_feedforward | "
                                                         "tip_regulation | two_time_scale | nonlinear_regulator | nested_loop | "
                                                         "rig_feedback | force_position"),
                                     {{"joint_pd", ControllerKind::JointPd},
                                      {"state_feedback", ControllerKind::StateFeedback},
                                      {"inversion", ControllerKind::Inversion},
                                      {"inversion_feedforward", ControllerKind::InversionFeedforward},
                                      {"tip_regulation", ControllerKind::TipRegulation},
                                      {"two_time_scale", ControllerKind::TwoTimeScale},
                                      {"nonlinear_regulator", ControllerKind::NonlinearRegulator},
                                      {"nested_loop", ControllerKind::NestedLoop},
                                      {"rig_feedback", ControllerKind::RigFeedback},
                                      {"force_position", ControllerKind::ForcePosition}});
  const std::string per_joint = "one per joint";
  spec.setpoint.assign(joints, 0.0);
  if (const Value* x = map.find("setpoint")) spec.setpoint = reals(*x, joints, per_joint, false);
  if (const Value* rate = map.find("rate")) spec.rate = nonnegative(*rate);
  if (spec.kind == ControllerKind::TipRegulation) {
    map.only({"type", "tip", "kp", "kd", "rate", "elbow"}, "a tip_regulation controller");
    spec.kp = reals(map.require("kp", "the joint PD's gains in N m/rad, " + per_joint), joints, per_joint, true);
    spec.kd = reals(map.require("kd", "the joint PD's gains in N m s/rad, " + per_joint), joints, per_joint, true);
    const Value& tip = map.require("tip", "the tip position p_d [x, y] in m");
    spec.tip = reals(tip, 2, "x and y in m", false);
    if (joints > 2) fail(tip, "tip regulation is defined for one or two joints");
    if (const Value* e = map.find("elbow")) spec.elbow_positive = choice<bool>(*e, {{"positive", true}, {"negative", false}});
    return spec;
  }
  if (spec.kind == ControllerKind::NonlinearRegulator) return regulator(map, spec, joints, states);
  if (spec.kind == ControllerKind::NestedLoop) return nested_loop(map, spec, joints, states, channels);
  if (spec.kind == ControllerKind::RigFeedback) return rig_feedback(map, spec, joints, channels);
  if (spec.kind == ControllerKind::ForcePosition) {
    // Rocco-Book's force/position control (control/force_position.hpp); its surfaces are the contact section's
    map.only({"type", "kp", "kd", "bandwidth", "damping", "setpoint", "force", "force_gain", "force_start", "fast",
              "fast_damping", "fast_filter", "fast_design", "fast_model", "position_feedback", "rate"},
             "a force_position controller");
    spec.rate = positive(map.require("rate", "the sampling rate in Hz (the law reads the contact force)"));
    spec.setpoint = reals(map.require("setpoint", "q^M [rad] on the surfaces (Rocco-Book (18)), " + per_joint), joints,
                          per_joint, false);
    spec.kp.clear(), spec.kd.clear();
    if (const Value* x = map.find("kp")) spec.kp = reals(*x, joints, per_joint, true);
    if (const Value* x = map.find("kd")) spec.kd = reals(*x, joints, per_joint, true);
    spec.bandwidth = 30.0, spec.damping = 0.6, spec.fast_damping = 0.6;
    if (const Value* x = map.find("bandwidth")) spec.bandwidth = positive(*x);
    if (const Value* x = map.find("damping")) spec.damping = positive(*x);
    if (const Value* x = map.find("force")) spec.force_setpoint = reals(*x, x->node.IsSequence() ? x->node.size() : 1, "one per contact surface [N]", false);
    if (const Value* x = map.find("force_gain")) spec.force_gain = nonnegative(*x);
    if (const Value* x = map.find("force_start")) spec.force_start = nonnegative(*x);
    if (const Value* x = map.find("fast")) spec.fast_control = boolean(*x);
    if (const Value* x = map.find("fast_damping")) {
      spec.fast_damping = positive(*x);
      if (!(spec.fast_damping < 1.0)) fail(*x, "must be in (0, 1), got " + shown(x->node.Scalar()));
    }
    if (const Value* x = map.find("fast_filter")) spec.fast_filter = positive(*x);
    if (const Value* x = map.find("fast_design")) spec.fast_design_free = choice<bool>(*x, {{"contact", false}, {"free", true}});
    if (const Value* x = map.find("position_feedback"))
      spec.chord_angles = choice<bool>(*x, {{"encoders", false}, {"chord_angles", true}});
    if (const Value* x = map.find("fast_model"))
      spec.fast_under_slow_loop = choice<bool>(*x, {{"boundary_layer", false}, {"slow_loop_closed", true}});
    return spec;
  }
  if (spec.kind == ControllerKind::Inversion || spec.kind == ControllerKind::InversionFeedforward ||
      spec.kind == ControllerKind::TwoTimeScale) {
    const bool ff = spec.kind == ControllerKind::InversionFeedforward;
    if (ff) map.only({"type", "kp", "kd", "rate", "reference", "gains"}, "an inversion_feedforward controller");
    else if (spec.kind == ControllerKind::TwoTimeScale)
      map.only({"type", "kp", "kd", "setpoint", "rate", "reference", "fast_poles", "fast_damping", "fast_rate"},
               "a two_time_scale controller");
    else map.only({"type", "kp", "kd", "setpoint", "rate", "reference", "output"}, "an inversion controller");
    if (const Value* fp = map.find("fast_poles")) {
      std::size_t deflections = states / 2 - joints;
      spec.fast_poles = poles(*fp, 2 * deflections);
      if (map.find("fast_damping")) fail(*fp, "give either fast_poles or fast_damping, not both");
    }
    if (const Value* fr = map.find("fast_rate")) {
      spec.fast_rate_from_deflection = choice<bool>(*fr, {{"measured", false}, {"backward_difference", true}});
      if (spec.fast_rate_from_deflection && !(spec.rate > 0.0)) fail(*fr, "backward_difference needs a sampled controller (rate > 0)");
    }
    if (const Value* fd = map.find("fast_damping")) {
      spec.fast_damping = positive(*fd);
      if (!(spec.fast_damping < 1.0)) fail(*fd, "must be in (0, 1), got " + shown(fd->node.Scalar()));
    }
    spec.kp = reals(map.require("kp", "K_P of (6.110) in 1/s^2, " + per_joint), joints, per_joint, true);
    spec.kd = reals(map.require("kd", "K_D of (6.110) in 1/s, " + per_joint), joints, per_joint, true);
    if (const Value* o = map.find("output")) {
      spec.output = choice<InversionOutput>(*o, {{"joints", InversionOutput::Joints}, {"tip", InversionOutput::Tip}});
      if (spec.output == InversionOutput::Tip && joints != 1) fail(*o, "the tip output is defined for one link");
    }
    if (const Value* g = map.find("gains")) spec.scheduled_gains = choice<bool>(*g, {{"scheduled", true}, {"constant", false}});
    const Value* ref = ff ? &map.require("reference", "the joint motion to track: {type: quintic, to, start, duration}")
                          : map.find("reference");
    if (ref) {
      const Map r(*this, *ref, {"type", "to", "start", "duration"});
      choice<int>(r.require("type", "quintic"), {{"quintic", 0}});
      spec.quintic = true;
      spec.reference_to = reals(r.require("to", "the end angles [rad], " + per_joint), joints, per_joint, false);
      if (const Value* st = r.find("start")) spec.reference_start = nonnegative(*st);
      spec.reference_duration = positive(r.require("duration", "the motion's duration [s]"));
      if (map.find("setpoint")) fail(*ref, "give either a setpoint or a reference, not both");
    }
    if (ff && !(spec.rate > 0.0))
      fail(map.self(), "an inversion_feedforward controller is sampled (its nominal is tabulated at the samples): give a rate > 0");
    return spec;
  }
  if (spec.kind == ControllerKind::JointPd) {
    map.only({"type", "kp", "kd", "setpoint", "rate", "gravity_compensation", "derivative"}, "a joint_pd controller");
    spec.kp = reals(map.require("kp", "proportional gains in N m/rad, " + per_joint), joints, per_joint, true);
    spec.kd = reals(map.require("kd", "derivative gains in N m s/rad, " + per_joint), joints, per_joint, true);
    if (const Value* g = map.find("gravity_compensation")) spec.gravity_compensation = boolean(*g);
    if (const Value* d = map.find("derivative")) {
      spec.rate_from_encoder = choice<bool>(*d, {{"rate", false}, {"backward_difference", true}});
      if (spec.rate_from_encoder && !(spec.rate > 0.0)) fail(*d, "backward_difference needs a sampled controller (rate > 0)");
    }
    return spec;
  }
  // state_feedback (control/state_feedback.hpp)
  map.only({"type", "setpoint", "rate", "design", "q", "r", "poles", "pure_damping", "decentralised", "observer"},
           "a state_feedback controller");
  const std::string per_state = "one per state: the coordinates, then their rates (" + std::to_string(states) + ")";
  if (const Value* d = map.find("design"))
    spec.design = choice<FeedbackDesign>(*d, {{"lqr", FeedbackDesign::Lqr}, {"poles", FeedbackDesign::Poles}});
  if (spec.design == FeedbackDesign::Lqr) {
    if (const Value* p = map.find("poles")) fail(*p, "poles belong to design: poles (this controller's design is lqr)");
    spec.q_weight = reals(map.require("q", "the LQR state weights, " + per_state), states, per_state, true);
    spec.r_weight.assign(joints, 1.0);
    if (const Value* r = map.find("r")) {
      spec.r_weight = reals(*r, joints, per_joint, true);
      for (double w : spec.r_weight)
        if (!(w > 0.0)) fail(*r, "the input weights must be > 0");
    }
  } else {
    for (const char* k : {"q", "r"})
      if (const Value* x = map.find(k)) fail(*x, "LQR weights belong to design: lqr (this controller's design is poles)");
    spec.poles = poles(map.require("poles", "the closed-loop poles [1/s]: numbers (real) or [re, im] (the pair re ± j im)"),
                       states);
  }
  if (const Value* p = map.find("pure_damping")) spec.pure_damping = boolean(*p);
  if (const Value* d = map.find("decentralised")) spec.decentralised = boolean(*d);
  if (const Value* o = map.find("observer")) {
    const Map obs(*this, *o, {"outputs", "poles", "speed", "warmup"});
    if (!(spec.rate > 0.0)) fail(*o, "an observer is sampled: give the controller a rate > 0");
    const Value& outs = obs.require("outputs", "the sensor channels the observer reads");
    for (const Value& item : list(outs)) {
      const std::string name = text(item);
      if (std::find(channels.begin(), channels.end(), name) == channels.end())
        fail(item, "'" + shown(name) + "' is not a sensor channel of this scenario (sensors: " +
                       (channels.empty() ? std::string("none") : join(channels, ", ")) + ")");
      spec.observer_outputs.push_back(name);
    }
    if (spec.observer_outputs.empty()) fail(outs, "expected at least one sensor channel");
    if (const Value* p = obs.find("poles")) spec.observer_poles = poles(*p, states);
    if (const Value* w = obs.find("warmup")) spec.observer_warmup = nonnegative(*w);
    if (const Value* sp = obs.find("speed")) {
      if (obs.find("poles")) fail(*sp, "give the observer either poles or a speed, not both");
      spec.observer_speed = positive(*sp);
    }
  }
  return spec;
}

// nonlinear_regulator (control/nonlinear_regulator.hpp): output, degree, the exosystem, F.
ControllerSpec Parser::regulator(const Map& map, ControllerSpec spec, std::size_t joints, std::size_t states) const {
  const std::string per_joint = "one per joint";
  map.only({"type", "output", "degree", "reference", "feedback", "kp", "kd", "q", "r", "rate"}, "a nonlinear_regulator controller");
  if (const Value* o = map.find("output"))
    spec.regulator_output = choice<RegulatorOutput>(*o, {{"tip", RegulatorOutput::Tip}, {"joints", RegulatorOutput::Joints}});
  if (const Value* d = map.find("degree")) {
    const long p = integer(*d);
    if (p < 1 || p > 8) fail(*d, "the degree of π must be in [1, 8], got " + std::to_string(p));
    spec.degree = static_cast<int>(p);
  }
  const Value& ref = map.require("reference", "the exosystem (6.144): {type: fourier, period, offset, cos, sin} or "
                                              "{type: go_and_return, displacement, duration, period, harmonics}");
  const Map r(*this, ref, {"type", "period", "offset", "cos", "sin", "displacement", "duration", "start", "order", "harmonics"});
  spec.go_and_return = choice<bool>(r.require("type", "fourier | go_and_return"), {{"fourier", false}, {"go_and_return", true}});
  spec.exo_period = positive(r.require("period", "the period P of y_d in s"));
  if (spec.go_and_return) {
    r.only({"type", "period", "displacement", "duration", "start", "order", "harmonics"}, "a go_and_return reference");
    spec.move_displacement = reals(r.require("displacement", "the move's Δy in rad, " + per_joint), joints, per_joint, false);
    const Value& dur = r.require("duration", "each move's duration in s (the way back starts half a period later)");
    spec.move_duration = positive(dur);
    if (!(spec.move_duration < 0.5 * spec.exo_period)) fail(dur, "each move must end before the way back: duration < period/2");
    if (const Value* st = r.find("start")) spec.move_start = nonnegative(*st);
    if (const Value* o = r.find("order")) {
      const long m = integer(*o);
      if (m < 2 || m > 20) fail(*o, "the smoothstep order must be in [2, 20] (ÿ_d continuous), got " + std::to_string(m));
      spec.move_order = static_cast<int>(m);
    }
    const Value& h = r.require("harmonics", "the Fourier terms kept (the exosystem's size: 2·harmonics + 1 per output)");
    const long n = integer(h);
    if (n < 1 || n > 2000) fail(h, "harmonics must be in [1, 2000], got " + std::to_string(n));
    spec.harmonics = static_cast<int>(n);
  } else {
    r.only({"type", "period", "offset", "cos", "sin"}, "a fourier reference");
    spec.exo_offset.assign(joints, 0.0);
    if (const Value* o = r.find("offset")) spec.exo_offset = reals(*o, joints, per_joint, false);
    const Value* c = r.find("cos");
    const Value* sn = r.find("sin");
    if (!c && !sn) fail(ref, "needs cos or sin terms: one list per harmonic k = 1, 2, …, " + per_joint);
    for (const auto& [v, out] : {std::make_pair(c, &spec.exo_cos), std::make_pair(sn, &spec.exo_sin)})
      if (v)
        for (const Value& item : list(*v)) out->push_back(reals(item, joints, per_joint, false));
    const std::size_t n = std::max(spec.exo_cos.size(), spec.exo_sin.size());
    if (n == 0) fail(c ? *c : *sn, "expected at least one harmonic");
    spec.exo_cos.resize(n, std::vector<double>(joints, 0.0));
    spec.exo_sin.resize(n, std::vector<double>(joints, 0.0));
  }
  if (const Value* f = map.find("feedback"))
    spec.regulator_feedback = choice<RegulatorFeedback>(*f, {{"joint_pd", RegulatorFeedback::JointPd}, {"lqr", RegulatorFeedback::Lqr}});
  if (spec.regulator_feedback == RegulatorFeedback::JointPd) {
    for (const char* k : {"q", "r"})
      if (const Value* x = map.find(k)) fail(*x, "LQR weights belong to feedback: lqr (this regulator's F is the joint PD)");
    spec.kp = reals(map.require("kp", "the PD-only F of (6.149) in N m/rad, " + per_joint), joints, per_joint, true);
    spec.kd = reals(map.require("kd", "the PD-only F of (6.149) in N m s/rad, " + per_joint), joints, per_joint, true);
  } else {
    for (const char* k : {"kp", "kd"})
      if (const Value* x = map.find(k)) fail(*x, "PD gains belong to feedback: joint_pd (this regulator's F is an LQR)");
    const std::string per_state = "one per state: the coordinates, then their rates (" + std::to_string(states) + ")";
    spec.q_weight = reals(map.require("q", "the LQR state weights, " + per_state), states, per_state, true);
    spec.r_weight.assign(joints, 1.0);
    if (const Value* rw = map.find("r")) {
      spec.r_weight = reals(*rw, joints, per_joint, true);
      for (double w : spec.r_weight)
        if (!(w > 0.0)) fail(*rw, "the input weights must be > 0");
    }
  }
  return spec;
}

// rig_feedback (control/rig_feedback.hpp): a vendor's per-joint state feedback with filtered derivatives.
ControllerSpec Parser::rig_feedback(const Map& map, ControllerSpec spec, std::size_t joints,
                                    const std::vector<std::string>& channels) const {
  map.only({"type", "gains_per_joint", "deflection", "filter", "rate", "setpoint", "reference"}, "a rig_feedback controller");
  const std::string per_joint = "one per joint";
  const Value& rate = map.require("rate", "the sampling rate in Hz (the rig's controller is digital)");
  spec.rate = positive(rate);
  const Value& g = map.require("gains_per_joint", "K per joint: [[K_theta, K_alpha, K_theta_rate, K_alpha_rate], ...] in the command's unit per rad, per rad/s");
  for (const Value& item : items(g, joints, per_joint)) spec.rig_gains.push_back(reals(item, 4, "K on (theta, alpha, theta rate, alpha rate)", false));
  if (const Value* d = map.find("deflection")) {
    for (const Value& item : items(*d, joints, per_joint)) {
      const std::string name = text(item);
      if (!name.empty() && std::find(channels.begin(), channels.end(), name) == channels.end())
        fail(item, "'" + shown(name) + "' is not a sensor channel of this scenario (sensors: " +
                       (channels.empty() ? std::string("none") : join(channels, ", ")) + "); \"\" for none");
      spec.deflection_channels.push_back(name);
    }
  }
  if (const Value* f = map.find("filter")) {
    const Map fm(*this, *f, {"frequency", "damping"});
    if (const Value* x = fm.find("frequency")) spec.filter_frequency = positive(*x);
    if (const Value* x = fm.find("damping")) spec.filter_damping = positive(*x);
  }
  if (const Value* r = map.find("reference")) {
    if (map.find("setpoint")) fail(*r, "give either a setpoint or a reference, not both");
    const Map rm(*this, *r, {"file", "column"});
    const Value& file = rm.require("file", "the CSV (a recording) holding the reference, with a t column");
    const std::string name = text(file);
    const fs::path resolved = resolve(base_dir_, name);
    std::error_code ec;
    if (!fs::is_regular_file(resolved, ec)) fail(file, "no such file: '" + shown(name, 200) + "'");
    spec.reference_file = resolved.string();
    for (const Value& item : items(rm.require("column", "the reference column, " + per_joint), joints, per_joint))
      spec.reference_columns.push_back(text(item));
  }
  return spec;
}

// nested_loop (control/nested_loop.hpp): Feliu's inner motor loop and outer tip loop, seed 002 sect. 4, 6.3-6.4.
ControllerSpec Parser::nested_loop(const Map& map, ControllerSpec spec, std::size_t joints, std::size_t states,
                                   const std::vector<std::string>& channels) const {
  map.only({"type", "masses", "profile", "motor_step", "rate", "outer_every", "bandwidth", "damping", "coulomb",
            "coulomb_velocity", "coupling", "derivative", "feedforward", "payload", "q", "r"},
           "a nested_loop controller");
  if (joints != 1) fail(map.self(), "the nested loop is a one-link law (seed 002's two-mass arm)");
  spec.rate = 1.0 / 0.003;
  if (const Value* r = map.find("rate")) spec.rate = positive(*r);
  const Value& masses = map.require("masses", "the point_angle sensor channels of the mass angles, hub to tip (the camera)");
  for (const Value& item : list(masses)) {
    const std::string name = text(item);
    if (std::find(channels.begin(), channels.end(), name) == channels.end())
      fail(item, "'" + shown(name) + "' is not a sensor channel of this scenario (sensors: " +
                     (channels.empty() ? std::string("none") : join(channels, ", ")) + ")");
    spec.masses.push_back(name);
  }
  const Value* profile = map.find("profile");
  const Value* step = map.find("motor_step");
  if (!profile && !step) fail(map.self(), "needs a profile {displacement, acceleration, snap} (the tip move) or a motor_step [rad]");
  if (profile && step) fail(*step, "give either a profile (the outer loop) or a motor_step (the inner loop alone), not both");
  if (step) {
    spec.motor_step = true;
    spec.motor_step_size = real(*step);
  } else {
    const Map p(*this, *profile, {"displacement", "acceleration", "snap"});
    spec.profile_displacement = real(p.require("displacement", "the tip's displacement in rad"));
    if (spec.profile_displacement == 0.0) fail(p.self(), "displacement must be non-zero");
    spec.profile_acceleration = positive(p.require("acceleration", "the profile's acceleration level A in rad/s^2"));
    spec.profile_snap = positive(p.require("snap", "the profile's fourth derivative C in rad/s^4"));
  }
  if (const Value* o = map.find("outer_every")) {
    const long k = integer(*o);
    if (k < 1 || k > 1000) fail(*o, "the outer loop's period in inner samples must be in [1, 1000], got " + std::to_string(k));
    spec.outer_every = static_cast<int>(k);
  }
  if (const Value* b = map.find("bandwidth")) spec.bandwidth = positive(*b);
  if (const Value* d = map.find("damping")) spec.damping = positive(*d);
  if (const Value* c = map.find("coulomb")) spec.coulomb = nonnegative(*c);
  if (const Value* c = map.find("coulomb_velocity")) spec.coulomb_velocity = positive(*c);
  if (const Value* c = map.find("coupling")) spec.coupling = boolean(*c);
  if (const Value* f = map.find("feedforward")) spec.feedforward = boolean(*f);
  if (const Value* d = map.find("derivative")) spec.rate_from_encoder = choice<bool>(*d, {{"rate", false}, {"backward_difference", true}});
  else spec.rate_from_encoder = true;
  if (const Value* m = map.find("payload")) spec.payload = positive(*m);
  const std::size_t masses_n = states / 2 - joints;
  if (const Value* q = map.find("q")) {
    spec.q_weight = reals(*q, 2 * masses_n, "one per mass angle, then one per mass rate", true);
    for (double w : spec.q_weight)
      if (w < 0.0) fail(*q, "the LQ state weights must be >= 0");
  }
  spec.r_weight = {1.0};
  if (const Value* r = map.find("r")) spec.r_weight = {positive(*r)};
  return spec;
}

std::vector<std::complex<double>> Parser::poles(const Value& v, std::size_t count) const {
  std::vector<std::complex<double>> out;
  for (const Value& item : list(v)) {
    if (item.node.IsSequence()) {
      const std::vector<Value> pair = list(item);
      if (pair.size() != 2) fail(item, "expected [re, im], got " + std::to_string(pair.size()) + " values");
      const double re = real(pair[0]), im = real(pair[1]);
      if (im == 0.0) {
        out.emplace_back(re, 0.0);
      } else {
        out.emplace_back(re, std::abs(im));
        out.emplace_back(re, -std::abs(im));
      }
    } else {
      out.emplace_back(real(item), 0.0);
    }
  }
  if (out.size() != count)
    fail(v, "expected " + std::to_string(count) + " poles (2 × the coordinates; [re, im] counts as two), got " +
                std::to_string(out.size()));
  return out;
}

std::vector<SensorSpec> Parser::sensors(const Value& v, const std::vector<LinkSpec>& links) const {
  std::vector<SensorSpec> out;
  std::vector<std::pair<std::string, std::string>> columns;  // column -> path of the sensor owning it
  const int count = static_cast<int>(links.size());
  auto one_based = [&](const Value& x, const char* what) {
    const long i = integer(x);
    if (i < 1 || i > count) {
      fail(x, "must be between 1 and " + std::to_string(count) + " (the number of " + what + "s), got " +
                  shown(x.node.Scalar()));
    }
    return static_cast<int>(i);
  };
  for (const Value& entry : list(v)) {
    const Map map(*this, entry, {"name", "type", "joint", "link", "position", "half_thickness", "gain", "bias", "resolution",
                                 "calibration", "unit"});
    SensorSpec spec;
    if (const Value* g = map.find("gain")) spec.gain = real(*g);
    if (const Value* b = map.find("bias")) spec.bias = real(*b);
    if (const Value* r = map.find("resolution")) spec.resolution = positive(*r);
    const Value& name = map.require("name", "the sensor's CSV column name");
    spec.name = text(name);
    if (!is_valid_column_name(spec.name)) {
      fail(name, "'" + shown(spec.name) + "' is not a usable column name (letters, digits, _ . -; starting with a "
                                          "letter or _)");
    }
    spec.kind = choice<SensorKind>(map.require("type", "joint_angle | strain | tip_acceleration | tip_position | point_angle | deflection"),
                                   {{"joint_angle", SensorKind::JointAngle},
                                    {"strain", SensorKind::Strain},
                                    {"tip_acceleration", SensorKind::TipAcceleration},
                                    {"tip_position", SensorKind::TipPosition},
                                    {"point_angle", SensorKind::PointAngle},
                                    {"deflection", SensorKind::Deflection}});
    switch (spec.kind) {
      case SensorKind::JointAngle:
        map.only({"name", "type", "joint", "gain", "bias", "resolution"}, "a joint_angle sensor");
        if (const Value* j = map.find("joint")) spec.joint = one_based(*j, "joint");
        break;
      case SensorKind::Strain:
      case SensorKind::PointAngle: {
        const bool strain = spec.kind == SensorKind::Strain;
        if (strain) map.only({"name", "type", "link", "position", "half_thickness", "gain", "bias", "resolution"}, "a strain sensor");
        else map.only({"name", "type", "link", "position", "gain", "bias", "resolution"}, "a point_angle sensor");
        if (const Value* l = map.find("link")) spec.link = one_based(*l, "link");
        const Value& position = map.require("position", "distance from the hub along the link in m");
        spec.position = real(position);
        const double length = links[static_cast<std::size_t>(spec.link - 1)].length;
        if (spec.position < 0.0 || spec.position > length) {
          std::ostringstream range;
          range << "must lie on link " << spec.link << ", 0 <= x <= " << length << " m, got "
                << shown(position.node.Scalar());
          fail(position, range.str());
        }
        if (strain) spec.half_thickness = positive(map.require("half_thickness", "half the link thickness in m"));
        else if (!(spec.position > 0.0)) fail(position, "must be > 0 (the angle of the point at the axis is undefined)");
        break;
      }
      case SensorKind::Deflection: {
        map.only({"name", "type", "link", "position", "half_thickness", "calibration", "unit", "gain", "bias", "resolution"},
                 "a deflection sensor");
        if (const Value* l = map.find("link")) spec.link = one_based(*l, "link");
        const double length = links[static_cast<std::size_t>(spec.link - 1)].length;
        if (const Value* p = map.find("position")) {
          spec.position = real(*p);
          if (spec.position < 0.0 || !(spec.position < length))
            fail(*p, "the gauge must lie on link " + std::to_string(spec.link) + ", 0 <= x < " + shown(std::to_string(length)) + " m");
        }
        spec.half_thickness = positive(map.require("half_thickness", "half the link thickness at the gauge in m"));
        if (const Value* c = map.find("calibration")) spec.calibration = positive(*c);
        if (const Value* u = map.find("unit")) spec.deflection_metres = choice<bool>(*u, {{"rad", false}, {"m", true}});
        break;
      }
      case SensorKind::TipAcceleration:
      case SensorKind::TipPosition:
        map.only({"name", "type", "link", "gain", "bias", "resolution"}, spec.kind == SensorKind::TipPosition ? "a tip_position sensor"
                                                                               : "a tip_acceleration sensor");
        if (const Value* l = map.find("link")) spec.link = one_based(*l, "link");
        break;
    }
    // The CSV columns this sensor adds must not collide with flexsim's own or another sensor's.
    std::vector<std::string> own = {spec.name};
    if (spec.kind == SensorKind::TipPosition) own = {spec.name + "_x", spec.name + "_y"};
    for (const std::string& column : own) {
      if (is_builtin_column(column)) {
        fail(name, "sensor column '" + column + "' collides with a column flexsim writes itself "
                                                "(t, thetaI, dthetaI, deltaI_J, ddeltaI_J, tauI, tip_x, tip_y, ...)");
      }
      for (const auto& [taken, owner] : columns) {
        if (taken == column) fail(name, "duplicate sensor column '" + column + "' (also from " + owner + ")");
      }
    }
    for (const std::string& column : own) columns.emplace_back(column, entry.path);
    out.push_back(spec);
  }
  return out;
}

SimulationOptions Parser::simulate(const Value& v, std::size_t joints, const std::vector<std::string>& channels) const {
  const Map map(*this, v, {"duration", "integrator", "method", "rtol", "atol", "output_rate", "max_step", "max_steps",
                           "torque_limit", "measurement_noise"});
  SimulationOptions spec;
  if (const Value* m = map.find("method"))
    spec.method = choice<SimulationMethod>(
        *m, {{"auto", SimulationMethod::Auto}, {"cvode", SimulationMethod::Cvode}, {"exact", SimulationMethod::Exact}});
  if (const Value* x = map.find("torque_limit")) {
    spec.torque_limit = x->node.IsScalar() ? std::vector<double>{positive(*x)} : reals(*x, joints, "one per joint", true);
    for (double l : spec.torque_limit)
      if (!(l > 0.0)) fail(*x, "every limit must be > 0 N m");
  }
  if (const Value* x = map.find("measurement_noise")) {
    const Map noise(*this, *x, {"joint_angle", "joint_rate", "sensors", "seed"});
    if (const Value* a = noise.find("joint_angle")) spec.noise_joint_angle = nonnegative(*a);
    if (const Value* r = noise.find("joint_rate")) spec.noise_joint_rate = nonnegative(*r);
    if (const Value* sn = noise.find("sensors")) {
      const Map per(*this, *sn, channels);
      for (const std::string& c : channels)
        if (const Value* sigma = per.find(c)) spec.noise_sensors.emplace_back(c, nonnegative(*sigma));
    }
    if (const Value* seed = noise.find("seed")) {
      const long k = integer(*seed);
      if (k < 0) fail(*seed, "must be >= 0, got " + shown(seed->node.Scalar()));
      spec.noise_seed = static_cast<unsigned long long>(k);
    }
  }
  if (const Value* x = map.find("duration")) spec.duration = positive(*x);
  if (const Value* x = map.find("integrator")) {
    spec.integrator = choice<Integrator>(
        *x, {{"cvode_bdf", Integrator::CvodeBdf}, {"cvode_adams", Integrator::CvodeAdams}});
  }
  if (const Value* x = map.find("rtol")) {
    spec.rtol = positive(*x);
    if (spec.rtol >= 1.0) fail(*x, "must be < 1 (a relative tolerance), got " + shown(x->node.Scalar()));
  }
  if (const Value* x = map.find("atol")) spec.atol = positive(*x);
  if (const Value* x = map.find("output_rate")) spec.output_rate = positive(*x);
  if (const Value* x = map.find("max_step")) spec.max_step = nonnegative(*x);
  if (const Value* x = map.find("max_steps")) {
    spec.max_steps = integer(*x);
    if (spec.max_steps < 1) fail(*x, "must be >= 1, got " + shown(x->node.Scalar()));
  }
  return spec;
}

OutputSpec Parser::output(const Value& v, const InputSpec& input) const {
  const Map map(*this, v, {"file", "energy"});
  OutputSpec spec;
  if (const Value* file = map.find("file")) {
    const std::string name = text(*file);
    spec.file = name == "-" ? name : resolve(base_dir_, name).string();  // "-" is stdout
    // A run must never overwrite the recording it replays.
    if (input.kind == InputKind::File && spec.file != "-" &&
        fs::absolute(spec.file).lexically_normal() == fs::absolute(input.file).lexically_normal()) {
      fail(*file, "is the input file '" + shown(input.file, 200) + "'; choose another output file");
    }
  }
  if (const Value* energy = map.find("energy")) spec.energy = boolean(*energy);
  return spec;
}

ContactSpec Parser::contact(const Value& v, std::size_t joints) const {
  const Map map(*this, v, {"surfaces", "method", "restitution", "tolerance"});
  ContactSpec spec;
  const Value& surfaces = map.require("surfaces", "a list of surfaces {name, point: [x, y], normal: [nx, ny]}");
  const std::vector<Value> items = list(surfaces);
  if (items.empty()) fail(surfaces, "expected at least one surface, got an empty list");
  for (const Value& item : items) {
    const Map m(*this, item, {"name", "point", "normal", "in_contact", "dependent", "bilateral"});
    ContactSurface cs;
    cs.surface.name = m.find("name") ? text(*m.find("name")) : "surface" + std::to_string(spec.surfaces.size() + 1);
    const Value& point = m.require("point", "[x, y] in m, a point of the surface");
    const std::vector<double> p = reals(point, 2, "[x, y] in m", false);
    cs.surface.point = Eigen::Vector2d(p[0], p[1]);
    const Value& normal = m.require("normal", "[nx, ny], towards the side the tip moves freely in");
    const std::vector<double> nv = reals(normal, 2, "[nx, ny]", false);
    cs.surface.normal = Eigen::Vector2d(nv[0], nv[1]);
    if (!(cs.surface.normal.norm() > 0.0)) fail(normal, "must not be the zero vector");
    if (const Value* x = m.find("in_contact")) cs.in_contact = boolean(*x);
    if (const Value* x = m.find("bilateral")) cs.bilateral = boolean(*x);
    if (const Value* x = m.find("dependent")) {
      const long j = integer(*x);
      if (j < 1 || j > static_cast<long>(joints))
        fail(*x, "joint " + std::to_string(j) + " out of range 1.." + std::to_string(joints));
      cs.dependent = static_cast<int>(j);
    }
    for (const ContactSurface& other : spec.surfaces)
      if (other.surface.name == cs.surface.name) fail(item, "surface name '" + shown(cs.surface.name) + "' given twice");
    spec.surfaces.push_back(cs);
  }
  if (spec.surfaces.size() > joints) fail(surfaces, std::to_string(spec.surfaces.size()) + " surfaces, more than the " +
                                                        std::to_string(joints) + " joints (the tip can be on m <= n at once)");
  if (const Value* x = map.find("method"))
    spec.method = choice<ContactMethod>(*x, {{"partitioned", ContactMethod::Partitioned}, {"dae", ContactMethod::Dae}});
  if (const Value* x = map.find("restitution")) {
    spec.restitution = nonnegative(*x);
    if (spec.restitution > 1.0) fail(*x, "must be in [0, 1] (0 plastic, 1 elastic), got " + shown(x->node.Scalar()));
  }
  if (const Value* x = map.find("tolerance")) spec.tolerance = positive(*x);
  return spec;
}

// Where a document's root node starts (the parse's check for a second document), ignoring everything else.
struct DocumentRoots : YAML::EventHandler {
  YAML::Mark last;
  bool pending = false;
  void root(const YAML::Mark& mark) {
    if (pending) last = mark;
    pending = false;
  }
  void OnDocumentStart(const YAML::Mark& mark) override { last = mark, pending = true; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { root(m); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { root(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string&) override { root(m); }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override { root(m); }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override { root(m); }
  void OnMapEnd() override {}
};

// Where the text's first token is a ',', ']' or '}' (after blanks, comments and a '---'), which yaml-cpp reads as
// an empty document; pos −1 when it is not.
YAML::Mark stray_flow_token(const std::string& text) {
  YAML::Mark m;
  m.pos = m.line = m.column = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (c == '\n') {
      ++i, ++m.line, m.column = 0;
      continue;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      ++i, ++m.column;
      continue;
    } else if (text.compare(i, 3, "---") == 0 && m.column == 0) {
      i += 3, m.column += 3;
      continue;
    } else {
      if (c == ',' || c == ']' || c == '}') {
        m.pos = static_cast<int>(i);
        return m;
      }
      break;
    }
  }
  m.pos = -1;
  return m;
}

Scenario Parser::parse(const std::string& text_in) {
  // The first document, then whether a second one starts. Not YAML::LoadAll: on a stray ',' outside a collection
  // yaml-cpp 0.7 returns an empty document for ever without consuming it, and LoadAll collects them until memory
  // runs out (yaml-cpp issue #1040, fixed upstream by PR #1319; found by tests/unit/test_fuzz.cpp).
  YAML::Node document;
  std::optional<YAML::Mark> second;
  try {
    document = YAML::Load(text_in);
    std::istringstream in(text_in);
    YAML::Parser events(in);
    DocumentRoots roots;
    if (events.HandleNextDocument(roots) && events.HandleNextDocument(roots)) second = roots.last;
  } catch (const YAML::ParserException& e) {
    fail(e.mark, "YAML syntax error", e.msg);
  } catch (const YAML::Exception& e) {
    fail(e.mark, "YAML error", e.msg);
  }
  if (document.IsNull()) {
    const YAML::Mark stray = stray_flow_token(text_in);
    if (stray.pos >= 0)
      fail(stray, "YAML syntax error", std::string("a '") + text_in[static_cast<std::size_t>(stray.pos)] + "' outside a flow collection");
    fail(YAML::Mark(), "(document)", "the scenario is empty; expected a map with at least a links section");
  }
  if (second) fail(*second, "(document)", "more than one YAML document; a scenario is a single document");
  const Value root{document, "", document.Mark()};
  if (!root.node.IsMap()) {
    fail(root.mark, "(document)", "expected a map of sections (name, links, ...), got " + describe(root.node));
  }
  const Map top(*this, root,
                {"name", "gravity", "dynamics", "links", "payload", "joints", "initial", "input", "controller", "trajectory",
                 "sensors", "simulate", "output", "contact"});

  Scenario s;
  if (const Value* name = top.find("name")) {
    s.name = text(*name);
  } else {
    s.name = origin_.empty() || origin_[0] == '<' ? "scenario" : fs::path(origin_).stem().string();
  }

  const Value& links = top.require("links", "a list of at least one link");
  const std::vector<Value> link_values = list(links);
  if (link_values.empty()) fail(links, "expected at least one link, got an empty list");
  std::size_t modes = 0;
  for (const Value& l : link_values) {
    s.arm.links.push_back(link(l));
    modes += static_cast<std::size_t>(s.arm.links.back().modes.count);
  }
  const std::size_t n = s.arm.links.size();
  if (const Value* j = top.find("joints")) {
    s.arm.joints = joints(*j, n);
  } else {
    s.arm.joints.assign(n, JointSpec{});
  }
  if (const Value* p = top.find("payload")) s.arm.payload = payload(*p);
  if (const Value* g = top.find("gravity")) s.arm.gravity = gravity(*g);
  if (const Value* d = top.find("dynamics")) {
    // Model options beyond the small-deflection model of sect. 6.2 (README "Scenarios").
    const Map dyn(*this, *d, {"geometric_stiffening", "inertia"});
    if (const Value* g = dyn.find("geometric_stiffening")) s.arm.geometric_stiffening = boolean(*g);
    if (const Value* i = dyn.find("inertia")) {
      s.arm.inertia_approximation = choice<InertiaApproximation>(
          *i, {{"exact", InertiaApproximation::Exact}, {"undeformed", InertiaApproximation::Undeformed},
               {"constant_delta_delta", InertiaApproximation::ConstantDeltaDelta},
               {"constant_coupling", InertiaApproximation::ConstantCoupling}});
    }
  }

  s.initial = initial(top.find("initial"), n, modes);
  if (const Value* x = top.find("input")) s.input = input(*x, s.arm.joints);
  if (const Value* x = top.find("sensors")) s.sensors = sensors(*x, s.arm.links);
  if (const Value* x = top.find("controller")) s.controller = controller(*x, n, 2 * (n + modes), sensor_columns(s.sensors));
  if (const Value* x = top.find("trajectory")) {
    if (top.find("input")) fail(*x, "trajectory and input are exclusive: the trajectory's torque is the input");
    if (s.controller.kind != ControllerKind::None && s.controller.kind != ControllerKind::JointPd)
      fail(*x, "only a joint_pd controller tracks a planned trajectory (state_feedback regulates about its set point; "
               "the inversion laws take a `reference`)");
    s.trajectory = trajectory(*x, s.arm.links);
    if (s.trajectory.kind == TrajectoryKind::WienerFeedforward && s.controller.kind != ControllerKind::JointPd)
      fail(*x, "a wiener_feedforward trajectory commands the motor angle (seed 002 (38)): it needs a controller of "
               "type joint_pd, the inner motor position loop that tracks it");
  }
  if (const Value* x = top.find("simulate")) s.simulate = simulate(*x, n, sensor_columns(s.sensors));
  s.controller.nominal_duration = s.simulate.duration;
  if (s.controller.kind == ControllerKind::NestedLoop && !s.initial.theta.empty())
    s.controller.profile_from = s.initial.theta[0];  // the tip profile starts where the arm rests
  if (s.controller.quintic) {  // the reference starts where the arm does
    s.controller.reference_from = s.initial.theta;
    s.controller.reference_from.resize(n, 0.0);
  }
  if (const Value* x = top.find("output")) s.output = output(*x, s.input);
  if (const Value* x = top.find("contact")) s.contact = contact(*x, n);
  if (s.controller.kind == ControllerKind::ForcePosition) {  // the force loop acts on the contact section's surfaces
    const Value& c = *top.find("controller");
    if (!s.contact.active()) fail(c, "a force_position controller needs a contact section (its surfaces are the force loop's)");
    for (const ContactSurface& cs : s.contact.surfaces) s.controller.force_surfaces.push_back(cs.surface);
    if (s.controller.force_setpoint.empty()) s.controller.force_setpoint.assign(s.contact.surfaces.size(), 0.0);
    if (s.controller.force_setpoint.size() != s.contact.surfaces.size())
      fail(c, "force: " + std::to_string(s.controller.force_setpoint.size()) + " set points for " +
                  std::to_string(s.contact.surfaces.size()) + " contact surfaces");
  }
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& origin, const std::string& base_dir) {
  return Parser(origin, base_dir).parse(yaml_text);
}

Scenario load_scenario(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, expected a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open scenario file (no such file or not readable)");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read scenario file");
  const fs::path parent = fs::path(path).parent_path();
  Scenario s = parse_scenario(buffer.str(), path, parent.empty() ? "." : parent.string());
  s.path = path;
  return s;
}

}  // namespace flexlink
