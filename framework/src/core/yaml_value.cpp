#include "osprey/core/yaml_value.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "osprey/core/limits.hpp"
#include "osprey/core/text.hpp"
#include "osprey/core/yaml_document.hpp"
#include "osprey/message.hpp"

namespace osprey {
namespace {

SourceLocation location(const std::string& origin, const YAML::Mark& mark) {
  // yaml-cpp marks are 0-based.
  return SourceLocation{origin, mark.line + 1, mark.column + 1};
}

std::string substitute_env(const std::string& text, const SourceLocation& where) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == '$' && i + 1 < text.size() && text[i + 1] == '{') {
      const std::size_t close = text.find('}', i + 2);
      if (close == std::string::npos)
        throw InputError(where, "unterminated '${' in '" + text + "'; expected ${NAME} or ${NAME:-default}");
      std::string inner = text.substr(i + 2, close - i - 2);
      std::string fallback;
      bool has_fallback = false;
      if (const std::size_t dash = inner.find(":-"); dash != std::string::npos) {
        fallback = inner.substr(dash + 2);
        inner = inner.substr(0, dash);
        has_fallback = true;
      }
      if (inner.empty()) throw InputError(where, "empty variable name in '" + text + "'");
      if (const char* env = std::getenv(inner.c_str())) {
        out += env;
      } else if (has_fallback) {
        out += fallback;
      } else {
        throw InputError(where,
                         "environment variable '" + inner + "' is not set; set it or write ${" + inner + ":-default}");
      }
      i = close + 1;
    } else {
      out += text[i++];
    }
  }
  return out;
}

Value scalar_value(const std::string& raw, bool quoted, const SourceLocation& where) {
  const std::string s = substitute_env(raw, where);
  Value v;
  if (quoted) {
    v = Value::from_string(s);
  } else if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") {
    v = Value();
  } else if (s == "true" || s == "True" || s == "TRUE") {
    v = Value::from_bool(true);
  } else if (s == "false" || s == "False" || s == "FALSE") {
    v = Value::from_bool(false);
  } else {
    std::int64_t i = 0;
    const char* first = s.data();
    const char* last = s.data() + s.size();
    const char* int_first = (*first == '+') ? first + 1 : first;
    if (auto [p, ec] = std::from_chars(int_first, last, i); ec == std::errc() && p == last) {
      v = Value::from_int(i);
    } else {
      double d = 0;
      if (auto [q, ec2] = std::from_chars(int_first, last, d); ec2 == std::errc() && q == last && std::isfinite(d)) {
        v = Value::from_double(d);
      } else if (s == ".inf" || s == "+.inf" || s == ".Inf") {
        v = Value::from_double(HUGE_VAL);
      } else if (s == "-.inf" || s == "-.Inf") {
        v = Value::from_double(-HUGE_VAL);
      } else {
        v = Value::from_string(s);
      }
    }
  }
  v.set_where(where);
  return v;
}

/// Bounds on the Value tree of one document. yaml-cpp shares an anchored node between its aliases,
/// so a few lines of nested aliases ("billion laughs") stand for an exponentially large tree, and
/// an alias inside its own anchor for an infinite one: the conversion counts what it builds.
struct Budget {
  static constexpr std::size_t kMaxValues = limits::kMaxYamlValues;
  static constexpr int kMaxNesting = limits::kMaxYamlNesting;
  std::size_t values = 0;
  int nesting = 0;
};

/// Enters one nested value: throws when the document outgrows its Budget.
class BudgetScope {
 public:
  BudgetScope(Budget& budget, const SourceLocation& where) : budget_(budget) {
    if (++budget_.values > Budget::kMaxValues)
      throw InputError(
          where, "the document expands to more than " + std::to_string(Budget::kMaxValues) + " values (YAML aliases?)");
    if (++budget_.nesting > Budget::kMaxNesting)
      throw InputError(where, "the document nests deeper than " + std::to_string(Budget::kMaxNesting) +
                                  " levels (a YAML alias inside its own anchor?)");
  }
  ~BudgetScope() { --budget_.nesting; }
  BudgetScope(const BudgetScope&) = delete;
  BudgetScope& operator=(const BudgetScope&) = delete;

 private:
  Budget& budget_;
};

Value convert(const YAML::Node& node, const std::string& origin, Budget& budget) {
  const SourceLocation where = location(origin, node.Mark());
  const BudgetScope scope(budget, where);
  switch (node.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null: {
      Value v;
      v.set_where(where);
      return v;
    }
    case YAML::NodeType::Scalar: {
      // A quoted scalar is a string, except one that is exactly "${VAR}": it takes the type of
      // the variable's value, so numbers can come from the environment in flow maps too.
      const std::string& text = node.Scalar();
      const bool whole_variable =
          text.size() > 3 && text.rfind("${", 0) == 0 && text.back() == '}' && text.find('}') == text.size() - 1;
      return scalar_value(text, node.Tag() == "!" && !whole_variable, where);
    }
    case YAML::NodeType::Sequence: {
      Value v = Value::make_list();
      v.set_where(where);
      for (const auto& item : node) v.push_back(convert(item, origin, budget));
      return v;
    }
    case YAML::NodeType::Map: {
      Value v = Value::make_map();
      v.set_where(where);
      for (const auto& kv : node) {
        const SourceLocation key_where = location(origin, kv.first.Mark());
        if (!kv.first.IsScalar()) throw InputError(key_where, "map keys must be plain names");
        const std::string key = kv.first.Scalar();
        if (const Value* first = v.find(key))
          throw InputError(key_where, "duplicate key '" + key + "' (first given at " + first->key_where().str() + ")");
        Value child = convert(kv.second, origin, budget);
        child.set_key_where(key_where);
        // A key's location is more useful than its value's for "unknown parameter" messages; the
        // value keeps its own when it has one (null values have no useful mark).
        if (child.is_null() || !child.where().known()) child.set_where(key_where);
        v.set(key, std::move(child));
      }
      return v;
    }
  }
  return Value();
}

/// Where each document's root node starts (nothing else: the node tree is built by YAML::Load).
class DocumentRoots final : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> roots;
  void OnDocumentStart(const YAML::Mark&) override { root_next_ = true; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { node(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { node(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string&) override { node(mark); }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(mark);
  }
  void OnMapEnd() override {}

 private:
  void node(const YAML::Mark& mark) {
    if (root_next_) roots.push_back(mark);
    root_next_ = false;
  }
  bool root_next_ = false;
};

/// Refuses a text of more than one document. At most two documents are read: yaml-cpp 0.7's
/// YAML::LoadAll loops forever, allocating a null document per turn, on a token no document
/// consumes (a ',' at the top level: `,'\nab` exhausted the memory; upstream yaml-cpp PR 1319),
/// and so would any loop over HandleNextDocument. A second document that starts where the first
/// did is that case: a syntax error at that character. Returns whether there is a document at all.
bool check_single_document(const std::string& text, const std::string& origin) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentRoots events;
  if (!parser.HandleNextDocument(events)) return false;
  if (!parser.HandleNextDocument(events)) return true;
  const YAML::Mark second = events.roots.size() == 2 ? events.roots[1] : YAML::Mark::null_mark();
  if (events.roots.size() == 2 && events.roots[0].pos == second.pos) {
    const std::size_t at = static_cast<std::size_t>(std::max(second.pos, 0));
    throw InputError(location(origin, second),
                     "YAML syntax error: unexpected '" +
                         (at < text.size() ? text.substr(at, 1) : std::string("end of file")) +
                         "' (not the start of a value)");
  }
  throw InputError(location(origin, second), "a second YAML document ('---'); a file holds exactly one document");
}

Value parse(std::string_view text, const std::string& origin) {
  try {
    const std::string whole(text);
    if (!check_single_document(whole, origin)) {
      Value v;
      v.set_where(SourceLocation{origin, 1, 1});
      return v;
    }
    Budget budget;
    return convert(YAML::Load(whole), origin, budget);
  } catch (const YAML::Exception& e) {
    throw InputError(location(origin, e.mark), "YAML syntax error: " + e.msg);
  }
}

void append_display(std::string& out, const Value& v) {
  switch (v.kind()) {
    case Value::Kind::Null: out += "null"; break;
    case Value::Kind::Bool: out += v.as_bool() ? "true" : "false"; break;
    case Value::Kind::Int: append_number(out, v.as_int()); break;
    case Value::Kind::Double: {
      const std::size_t start = out.size();
      append_number(out, v.as_double());
      // Keep 3.0 distinguishable from the integer 3 in messages.
      if (out.find_first_of(".eEin", start) == std::string::npos) out += ".0";
      break;
    }
    case Value::Kind::String: out += "\"" + v.as_string() + "\""; break;
    case Value::Kind::List: {
      out += "[";
      bool first = true;
      for (const Value& e : v.as_list()) {
        if (!first) out += ", ";
        first = false;
        append_display(out, e);
      }
      out += "]";
      break;
    }
    case Value::Kind::Map: {
      out += "{";
      bool first = true;
      for (const auto& [k, e] : v.as_map()) {
        if (!first) out += ", ";
        first = false;
        out += k + ": ";
        append_display(out, e);
      }
      out += "}";
      break;
    }
  }
}

}  // namespace

Value load_yaml_file(const std::filesystem::path& file) {
  return parse(yaml::read_input_file(file, yaml::Format{"YAML", ""}), file.string());
}

Value load_yaml_string(std::string_view text, const std::string& origin) { return parse(text, origin); }

Value parse_yaml_scalar(std::string_view text, const std::string& origin) { return parse(text, origin); }

std::string to_display_string(const Value& v) {
  std::string out;
  append_display(out, v);
  return out;
}

void check_keys(const Value& map, const std::vector<std::string>& allowed, const std::string& what) {
  for (const auto& [k, v] : map.as_map())
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
      throw InputError(v.key_where(), "unknown key '" + k + "' in " + what + text::did_you_mean(k, allowed) +
                                          "; expected one of " + text::quoted_list(allowed));
}

}  // namespace osprey
