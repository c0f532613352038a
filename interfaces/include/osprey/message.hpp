// Messages: plain C++ structs with a timestamp and a static field list.
//
// A message type T has
//   static constexpr std::string_view kTypeName = "osprey.msg.Name";  // unique, versioned by name
//   Time stamp;                                                       // executor clock
//   OSPREY_FIELDS(name, ...)            // osprey/fields.hpp: everything but stamp, which declares
//   template <class Self, class Visitor> static void fields(Self& m, Visitor&& v) {
//     v("name", m.name); ...            // (written out by hand where a name is not a member's)
//   }
// Fields may be arithmetic, std::string, contiguous containers of double/float/int (std::vector,
// std::array, Eigen vectors and matrices: anything with data() and size()), or nested structs
// that have their own static fields(). The field list drives the recorder's CSV, JSON printing
// and the network conversions, so a type is described once.
#pragma once

#include <charconv>
#include <concepts>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>

#include "osprey/time.hpp"

namespace osprey {

namespace detail {
struct NullVisitor {
  template <class F>
  void operator()(std::string_view, F&&) const {}
};
}  // namespace detail

template <class T>
concept Message = requires(const T& m, T& w) {
  { T::kTypeName } -> std::convertible_to<std::string_view>;
  { m.stamp } -> std::convertible_to<Time>;
  T::fields(m, detail::NullVisitor{});
  T::fields(w, detail::NullVisitor{});
};

template <class T>
concept HasFields = requires(const T& m) {
  T::fields(m, detail::NullVisitor{});
};

template <class T>
concept ContiguousNumbers = requires(const T& c) {
  { c.size() } -> std::convertible_to<std::size_t>;
  { *c.data() } -> std::convertible_to<double>;
}
&&!std::is_same_v<std::remove_cvref_t<T>, std::string>;

/// Appends the shortest decimal text that reads back to exactly the same double.
inline void append_number(std::string& out, double x) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  (void)ec;
  out.append(buf, end);
}
inline void append_number(std::string& out, std::int64_t x) {
  char buf[24];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  (void)ec;
  out.append(buf, end);
}

namespace detail {

/// Writes the CSV header names of a message's fields: "a", "v.0", "v.1", "nested.x", ...
struct CsvHeaderVisitor {
  std::string& out;
  std::string prefix;
  template <class F>
  void operator()(std::string_view name, const F& f) {
    const std::string full = prefix.empty() ? std::string(name) : prefix + "." + std::string(name);
    if constexpr (HasFields<F>) {
      CsvHeaderVisitor inner{out, full};
      F::fields(f, inner);
    } else if constexpr (ContiguousNumbers<F>) {
      for (std::size_t i = 0; i < static_cast<std::size_t>(f.size()); ++i) {
        out += ',';
        out += full;
        out += '.';
        out += std::to_string(i);
      }
    } else {
      out += ',';
      out += full;
    }
  }
};

/// Writes the CSV values of a message's fields, in the order of CsvHeaderVisitor.
struct CsvRowVisitor {
  std::string& out;
  template <class F>
  void operator()(std::string_view, const F& f) {
    if constexpr (HasFields<F>) {
      F::fields(f, *this);
    } else if constexpr (ContiguousNumbers<F>) {
      const auto* p = f.data();
      for (std::size_t i = 0; i < static_cast<std::size_t>(f.size()); ++i) {
        out += ',';
        append_number(out, static_cast<double>(p[i]));
      }
    } else if constexpr (std::is_same_v<F, bool>) {
      out += f ? ",1" : ",0";
    } else if constexpr (std::is_integral_v<F> || std::is_enum_v<F>) {
      out += ',';
      append_number(out, static_cast<std::int64_t>(f));
    } else if constexpr (std::is_floating_point_v<F>) {
      out += ',';
      append_number(out, static_cast<double>(f));
    } else if constexpr (std::is_convertible_v<F, std::string_view>) {
      out += ",\"";
      for (char c : std::string_view(f)) {
        if (c == '"') out += '"';
        out += c;
      }
      out += '"';
    } else {
      static_assert(sizeof(F) == 0, "field type not supported by the CSV recorder");
    }
  }
};

}  // namespace detail

/// Type-erased description of a message type, so the host can record and route messages of types
/// it was not compiled with. Compare types by name: each library has its own instance.
struct MessageTypeInfo {
  std::string_view name;
  /// Appends ",field,..." (header) for a sample message: sizes of dynamic fields come from it.
  void (*csv_header)(const void* message, std::string& out);
  /// Appends ",value,..." for a message.
  void (*csv_row)(const void* message, std::string& out);
  Time (*stamp)(const void* message);
};

template <Message T>
const MessageTypeInfo& message_type() {
  static const MessageTypeInfo info{T::kTypeName,
                                    [](const void* m, std::string& out) {
                                      detail::CsvHeaderVisitor v{out, {}};
                                      T::fields(*static_cast<const T*>(m), v);
                                    },
                                    [](const void* m, std::string& out) {
                                      detail::CsvRowVisitor v{out};
                                      T::fields(*static_cast<const T*>(m), v);
                                    },
                                    [](const void* m) { return static_cast<const T*>(m)->stamp; }};
  return info;
}

}  // namespace osprey
