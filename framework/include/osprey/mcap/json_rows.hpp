// The recorder's rows as JSON messages, and back (MCAP recordings, `osprey log convert`).
//
// A recorded row is the CSV line the message's field list formats (osprey/message.hpp): header
// "stamp,x.0,x.1,valid" and values in shortest round-trip decimal. Its JSON message has the same
// fields in the same order, nested as the header names them: `name.0, name.1, ...` is an array,
// `outer.inner` an object ({"x":[0.5,1],"valid":1}); the stamp is the MCAP record's log and
// publish time, not a field. Number texts are copied as they are, so CSV -> JSON -> CSV gives the
// same bytes; JSON has no NaN or infinity: NaN (and an empty cell) is null, +-infinity is
// +-1e999 (JSON's grammar allows it; JavaScript and Python read it as infinity).
//
// The JSON schema (draft 2020-12) of a layout has every field the header names. The kinds come from
// the message type's field list where the framework knows the type (FieldKinds, field_kinds():
// every type of interfaces/include/osprey/messages/ but the camera frame): a bool is a JSON
// boolean {"type":"boolean"} (true/false, 1/0 in the CSV), an integer or enum {"type":"integer"},
// a float {"type":["number","null"]}, text {"type":"string"}; a fixed-size array (Eigen fixed size,
// std::array) has minItems = maxItems, a std::vector or dynamic Eigen vector does not. For another
// type (a plugin's own) the header and a sample row decide: quoted cells are strings, the rest numbers.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace osprey::mcap {

/// What a message type's field list says of a field: its JSON kind and, for an array, its fixed
/// size (0: variable). Keyed by the CSV name without the element index ("tip", "pose.position").
struct FieldKind {
  enum Kind { number, integer, boolean, string } kind = number;
  bool array = false;
  std::size_t fixed_size = 0;
};
using FieldKinds = std::vector<std::pair<std::string, FieldKind>>;

/// The field kinds of a message type the framework knows (by kTypeName), or null.
const FieldKinds* field_kinds(std::string_view type_name);

class RowLayout {
 public:
  /// `header`: a CSV header line (no newline), first column "stamp". `sample`: a row of it, whose
  /// quoted cells make the schema's string fields (may be empty).
  RowLayout(std::string_view header, std::string_view sample = {}, const FieldKinds* kinds = nullptr);

  /// The JSON object of `row` (a CSV line of this header, no newline), appended to `out`; the
  /// stamp cell is returned in `stamp`. False when the row's first cell is not an integer stamp.
  bool append_json(std::string_view row, std::string& out, std::int64_t& stamp) const;
  /// The JSON schema of the layout.
  std::string schema(std::string_view title) const;
  std::size_t columns() const { return columns_; }

 private:
  struct Piece {
    std::string literal;  // before the value
    std::size_t column;   // 1.. (0: the closing literal)
    bool boolean;         // "1"/"0" cells are true/false
  };
  std::vector<Piece> pieces_;
  std::string closing_;
  std::string schema_body_;
  std::size_t columns_ = 0;
};

/// The fields of a JSON message flattened to CSV: "x.0,x.1,valid" (`header`, without "stamp") and
/// "0.5,1,1" (`row`), the inverse of RowLayout. Throws InputError (with `what` naming the message)
/// when `json` is not valid JSON.
void flatten_json(std::string_view json, std::string& header, std::string& row, const std::string& what);

/// Splits a CSV line into its cells (quoted cells keep their quotes).
std::vector<std::string_view> split_csv_cells(std::string_view line);

}  // namespace osprey::mcap
