// A parameter value tree, as read from a graph file, with the place it came from.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace osprey {

/// Where a value was written: file, 1-based line and column (0 when unknown, e.g. defaults).
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;

  bool known() const { return !file.empty(); }
  /// "file:line:column", or "file" or "<default>" when parts are unknown.
  std::string str() const {
    if (file.empty()) return "<default>";
    if (line <= 0) return file;
    return file + ":" + std::to_string(line) + ":" + std::to_string(column);
  }
};

/// User input that is wrong (graph, model, calibration, CLI argument): the host exits with code 2.
/// The message names where (file:line:column or field) and what was expected.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  InputError(const SourceLocation& where, const std::string& message)
      : std::runtime_error(where.str() + ": " + message) {}
};

/// A dynamically typed value: null, bool, integer, double, string, list or map. Maps keep the
/// order in which keys were written, so that everything derived from them is deterministic.
class Value {
 public:
  enum class Kind { Null, Bool, Int, Double, String, List, Map };
  using List = std::vector<Value>;
  using Map = std::vector<std::pair<std::string, Value>>;

  Value() = default;
  static Value from_bool(bool b) {
    Value v;
    v.kind_ = Kind::Bool;
    v.b_ = b;
    return v;
  }
  static Value from_int(std::int64_t i) {
    Value v;
    v.kind_ = Kind::Int;
    v.i_ = i;
    return v;
  }
  static Value from_double(double d) {
    Value v;
    v.kind_ = Kind::Double;
    v.d_ = d;
    return v;
  }
  static Value from_string(std::string s) {
    Value v;
    v.kind_ = Kind::String;
    v.s_ = std::move(s);
    return v;
  }
  static Value make_list() {
    Value v;
    v.kind_ = Kind::List;
    return v;
  }
  static Value make_map() {
    Value v;
    v.kind_ = Kind::Map;
    return v;
  }
  static Value from_doubles(const std::vector<double>& values) {
    Value v = make_list();
    for (double d : values) v.list_.push_back(from_double(d));
    return v;
  }

  Kind kind() const { return kind_; }
  bool is_null() const { return kind_ == Kind::Null; }
  bool is_bool() const { return kind_ == Kind::Bool; }
  bool is_int() const { return kind_ == Kind::Int; }
  bool is_number() const { return kind_ == Kind::Int || kind_ == Kind::Double; }
  bool is_string() const { return kind_ == Kind::String; }
  bool is_list() const { return kind_ == Kind::List; }
  bool is_map() const { return kind_ == Kind::Map; }

  bool as_bool() const {
    expect(Kind::Bool);
    return b_;
  }
  std::int64_t as_int() const {
    expect(Kind::Int);
    return i_;
  }
  /// Integers convert to double.
  double as_double() const {
    if (kind_ == Kind::Int) return static_cast<double>(i_);
    expect(Kind::Double);
    return d_;
  }
  const std::string& as_string() const {
    expect(Kind::String);
    return s_;
  }
  const List& as_list() const {
    expect(Kind::List);
    return list_;
  }
  List& as_list() {
    expect(Kind::List);
    return list_;
  }
  const Map& as_map() const {
    expect(Kind::Map);
    return map_;
  }
  Map& as_map() {
    expect(Kind::Map);
    return map_;
  }

  /// Map lookup; nullptr when absent or not a map.
  const Value* find(std::string_view key) const {
    if (kind_ != Kind::Map) return nullptr;
    for (const auto& [k, v] : map_)
      if (k == key) return &v;
    return nullptr;
  }
  Value* find(std::string_view key) { return const_cast<Value*>(static_cast<const Value&>(*this).find(key)); }
  /// Sets (or replaces) a map entry, keeping the first position of an existing key.
  Value& set(std::string_view key, Value v) {
    expect(Kind::Map);
    if (Value* existing = find(key)) {
      *existing = std::move(v);
      return *existing;
    }
    map_.emplace_back(std::string(key), std::move(v));
    return map_.back().second;
  }
  bool erase(std::string_view key) {
    expect(Kind::Map);
    for (auto it = map_.begin(); it != map_.end(); ++it)
      if (it->first == key) {
        map_.erase(it);
        return true;
      }
    return false;
  }
  void push_back(Value v) {
    expect(Kind::List);
    list_.push_back(std::move(v));
  }

  const SourceLocation& where() const { return where_; }
  void set_where(SourceLocation where) { where_ = std::move(where); }
  /// Where the key that holds this value in its parent map was written (unknown otherwise).
  const SourceLocation& key_where() const { return key_where_.known() ? key_where_ : where_; }
  void set_key_where(SourceLocation where) { key_where_ = std::move(where); }

  static const char* kind_name(Kind k) {
    switch (k) {
      case Kind::Null: return "null";
      case Kind::Bool: return "bool";
      case Kind::Int: return "integer";
      case Kind::Double: return "number";
      case Kind::String: return "string";
      case Kind::List: return "list";
      case Kind::Map: return "map";
    }
    return "?";
  }

 private:
  void expect(Kind k) const {
    if (kind_ != k) throw InputError(where_, std::string("expected ") + a_kind(k) + ", got " + a_kind(kind_));
  }

 public:
  /// "a string", "an integer", ...
  static std::string a_kind(Kind k) {
    const std::string n = kind_name(k);
    return (n[0] == 'i' ? "an " : "a ") + n;
  }

 private:
  Kind kind_ = Kind::Null;
  bool b_ = false;
  std::int64_t i_ = 0;
  double d_ = 0.0;
  std::string s_;
  List list_;
  Map map_;
  SourceLocation where_;
  SourceLocation key_where_;
};

}  // namespace osprey
