// OSPREY_FIELDS(a, b, ...): a message's field list (osprey/message.hpp), written once.
//
// Inside a struct, OSPREY_FIELDS(position, orientation) declares
//   template <class Self, class V> static void fields(Self& m, V&& v) {
//     v("position", m.position); v("orientation", m.orientation);
//   }
// so the name a field is recorded, printed and sent under is always the member's own. Up to 64
// fields. Written by hand: the repetition needs the preprocessor (C++20 __VA_OPT__), and no
// packaged library on Debian 12 (Boost 1.74 has no Boost.Describe) offers it.
#pragma once

#define OSPREY_DETAIL_EXPAND(...) OSPREY_DETAIL_EXPAND3(OSPREY_DETAIL_EXPAND3(OSPREY_DETAIL_EXPAND3(__VA_ARGS__)))
#define OSPREY_DETAIL_EXPAND3(...) OSPREY_DETAIL_EXPAND2(OSPREY_DETAIL_EXPAND2(OSPREY_DETAIL_EXPAND2(__VA_ARGS__)))
#define OSPREY_DETAIL_EXPAND2(...) OSPREY_DETAIL_EXPAND1(OSPREY_DETAIL_EXPAND1(OSPREY_DETAIL_EXPAND1(__VA_ARGS__)))
#define OSPREY_DETAIL_EXPAND1(...) __VA_ARGS__
#define OSPREY_DETAIL_PARENS ()
#define OSPREY_DETAIL_VISIT(field) v(#field, m.field);
#define OSPREY_DETAIL_VISIT_EACH(first, ...) \
  OSPREY_DETAIL_VISIT(first) __VA_OPT__(OSPREY_DETAIL_VISIT_AGAIN OSPREY_DETAIL_PARENS(__VA_ARGS__))
#define OSPREY_DETAIL_VISIT_AGAIN() OSPREY_DETAIL_VISIT_EACH

#define OSPREY_FIELDS(...)                                                  \
  template <class Self, class V>                                            \
  static void fields([[maybe_unused]] Self& m, [[maybe_unused]] V&& v) {    \
    __VA_OPT__(OSPREY_DETAIL_EXPAND(OSPREY_DETAIL_VISIT_EACH(__VA_ARGS__))) \
  }
