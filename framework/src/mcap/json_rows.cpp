#include "osprey/mcap/json_rows.hpp"

#include <charconv>
#include <memory>

#include "osprey/value.hpp"

namespace osprey::mcap {
namespace {

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

void json_string(std::string& out, std::string_view s) {
  out += '"';
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20) {
      static const char* hex = "0123456789abcdef";
      out += "\\u00";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += c;
    }
  }
  out += '"';
}

struct Node {
  std::string name;
  bool array = false;      // children are named 0, 1, ...
  std::size_t column = 0;  // a leaf: its column (1..)
  FieldKind::Kind kind = FieldKind::number;
  std::size_t fixed_size = 0;  // an array of a fixed size
  std::vector<std::unique_ptr<Node>> children;

  Node* child(std::string_view n) {
    for (auto& c : children)
      if (c->name == n) return c.get();
    children.push_back(std::make_unique<Node>());
    children.back()->name = std::string(n);
    return children.back().get();
  }
};

struct RawPiece {
  std::string literal;
  std::size_t column;
  bool boolean;
};

void emit(const Node& n, std::vector<RawPiece>& pieces, std::string& literal) {
  if (n.children.empty()) {
    pieces.push_back({std::move(literal), n.column, n.kind == FieldKind::boolean});
    literal.clear();
    return;
  }
  literal += n.array ? '[' : '{';
  bool first = true;
  for (const auto& c : n.children) {
    if (!first) literal += ',';
    first = false;
    if (!n.array) {
      json_string(literal, c->name);
      literal += ':';
    }
    emit(*c, pieces, literal);
  }
  literal += n.array ? ']' : '}';
}

void schema_of(const Node& n, std::string& out) {
  if (n.children.empty()) {
    switch (n.kind) {
      case FieldKind::string: out += R"({"type":"string"})"; break;
      case FieldKind::boolean: out += R"({"type":"boolean"})"; break;
      case FieldKind::integer: out += R"({"type":"integer"})"; break;
      case FieldKind::number: out += R"({"type":["number","null"]})"; break;
    }
    return;
  }
  if (n.array) {
    out += R"({"type":"array","items":)";
    schema_of(*n.children.front(), out);
    if (n.fixed_size > 0) {
      const std::string size = std::to_string(n.fixed_size);
      out += R"(,"minItems":)" + size + R"(,"maxItems":)" + size;
    }
    out += '}';
    return;
  }
  out += R"({"type":"object","properties":{)";
  bool first = true;
  for (const auto& c : n.children) {
    if (!first) out += ',';
    first = false;
    json_string(out, c->name);
    out += ':';
    schema_of(*c, out);
  }
  out += "}}";
}

void append_cell(std::string& out, std::string_view cell) {
  if (cell.empty() || cell == "nan" || cell == "-nan") {
    out += "null";
  } else if (cell.front() == '"') {
    // CSV quoting: "" inside quotes is one quote.
    std::string text;
    const std::string_view inner = cell.size() >= 2 ? cell.substr(1, cell.size() - 2) : std::string_view{};
    for (std::size_t i = 0; i < inner.size(); ++i) {
      text += inner[i];
      if (inner[i] == '"' && i + 1 < inner.size() && inner[i + 1] == '"') ++i;
    }
    json_string(out, text);
  } else if (cell == "inf") {
    out += "1e999";
  } else if (cell == "-inf") {
    out += "-1e999";
  } else {
    out += cell;
  }
}

}  // namespace

std::vector<std::string_view> split_csv_cells(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t begin = 0;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '"') {
      quoted = !quoted;
    } else if (line[i] == ',' && !quoted) {
      cells.push_back(line.substr(begin, i - begin));
      begin = i + 1;
    }
  }
  cells.push_back(line.substr(begin));
  return cells;
}

RowLayout::RowLayout(std::string_view header, std::string_view sample, const FieldKinds* kinds) {
  const std::vector<std::string_view> names = split_csv_cells(header);
  const std::vector<std::string_view> cells = split_csv_cells(sample);
  columns_ = names.size();
  Node root;
  for (std::size_t col = 1; col < names.size(); ++col) {
    Node* n = &root;
    Node* parent = nullptr;
    std::string_view rest = names[col];
    while (true) {
      const std::size_t dot = rest.find('.');
      const std::string_view part = rest.substr(0, dot);
      if (all_digits(part) && n != &root) n->array = n->array || n->children.empty();
      parent = n;
      n = n->child(part);
      if (dot == std::string_view::npos) break;
      rest.remove_prefix(dot + 1);
    }
    n->column = col;
    const bool quoted = col < cells.size() && !cells[col].empty() && cells[col].front() == '"';
    n->kind = quoted ? FieldKind::string : FieldKind::number;
    if (kinds) {
      const std::string_view full = names[col];
      const std::size_t dot = full.rfind('.');
      const bool element = parent && parent->array && dot != std::string_view::npos;
      const std::string_view key = element ? full.substr(0, dot) : full;
      for (const auto& [name, kind] : *kinds) {
        if (name != key || kind.array != element) continue;
        n->kind = kind.kind;
        if (element) parent->fixed_size = kind.fixed_size;
        break;
      }
    }
  }
  std::vector<RawPiece> pieces;
  std::string literal;
  if (root.children.empty()) {
    literal = "{}";
  } else {
    emit(root, pieces, literal);
  }
  for (auto& p : pieces) pieces_.push_back({std::move(p.literal), p.column, p.boolean});
  closing_ = std::move(literal);
  schema_of(root, schema_body_);
  if (root.children.empty()) schema_body_ = R"({"type":"object","properties":{}})";
}

bool RowLayout::append_json(std::string_view row, std::string& out, std::int64_t& stamp) const {
  std::size_t begin = 0, column = 0, piece = 0;
  bool quoted = false;
  const auto cell_done = [&](std::string_view cell) {
    if (column == 0) {
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), stamp);
      return ec == std::errc{} && end == cell.data() + cell.size();
    }
    if (piece < pieces_.size() && pieces_[piece].column == column) {
      out += pieces_[piece].literal;
      if (pieces_[piece].boolean && (cell == "0" || cell == "1"))
        out += cell == "1" ? "true" : "false";
      else
        append_cell(out, cell);
      ++piece;
    }
    return true;
  };
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (row[i] == '"') {
      quoted = !quoted;
    } else if (row[i] == ',' && !quoted) {
      if (!cell_done(row.substr(begin, i - begin))) return false;
      ++column;
      begin = i + 1;
    }
  }
  if (!cell_done(row.substr(begin))) return false;
  for (; piece < pieces_.size(); ++piece) {  // a row with fewer cells: null
    out += pieces_[piece].literal;
    out += "null";
  }
  out += closing_;
  return true;
}

std::string RowLayout::schema(std::string_view title) const {
  std::string out = R"({"$schema":"https://json-schema.org/draft/2020-12/schema","title":)";
  json_string(out, title);
  out += ',';
  // schema_body_ is {"type":"object",...}: merged after the title.
  out.append(schema_body_, 1);
  return out;
}

// ---- JSON -> CSV cells. ----

namespace {

struct Flattener {
  std::string_view s;
  const std::string& what;
  std::size_t at = 0;
  std::string& header;
  std::string& row;
  bool first = true;

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(what + ": not valid JSON at character " + std::to_string(at) + " (" + why + ")");
  }
  void space() {
    while (at < s.size() && (s[at] == ' ' || s[at] == '\t' || s[at] == '\n' || s[at] == '\r')) ++at;
  }
  void cell(const std::string& name, std::string_view text) {
    if (!first) {
      header += ',';
      row += ',';
    }
    first = false;
    header += name;
    row += text;
  }
  std::string string_token() {
    if (at >= s.size() || s[at] != '"') fail("expected a string");
    ++at;
    std::string out;
    while (true) {
      if (at >= s.size()) fail("unterminated string");
      const char c = s[at++];
      if (c == '"') return out;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (at >= s.size()) fail("unterminated escape");
      const char e = s[at++];
      switch (e) {
        case '"':
        case '\\':
        case '/': out += e; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          if (s.size() - at < 4) fail("short \\u escape");
          unsigned code = 0;
          const auto [end, ec] = std::from_chars(s.data() + at, s.data() + at + 4, code, 16);
          if (ec != std::errc{} || end != s.data() + at + 4) fail("bad \\u escape");
          at += 4;
          if (code < 0x80) {
            out += static_cast<char>(code);
          } else if (code < 0x800) {
            out += static_cast<char>(0xc0 | (code >> 6));
            out += static_cast<char>(0x80 | (code & 0x3f));
          } else {
            out += static_cast<char>(0xe0 | (code >> 12));
            out += static_cast<char>(0x80 | ((code >> 6) & 0x3f));
            out += static_cast<char>(0x80 | (code & 0x3f));
          }
          break;
        }
        default: fail("bad escape");
      }
    }
  }
  void value(const std::string& name, int depth) {
    if (depth > 64) fail("nested more than 64 deep");
    space();
    if (at >= s.size()) fail("unexpected end");
    const char c = s[at];
    const auto prefix = [&](const std::string& child) { return name.empty() ? child : name + "." + child; };
    if (c == '{') {
      ++at;
      space();
      if (at < s.size() && s[at] == '}') {
        ++at;
        return;
      }
      while (true) {
        space();
        const std::string key = string_token();
        space();
        if (at >= s.size() || s[at] != ':') fail("expected ':'");
        ++at;
        value(prefix(key), depth + 1);
        space();
        if (at < s.size() && s[at] == ',') {
          ++at;
          continue;
        }
        if (at < s.size() && s[at] == '}') {
          ++at;
          return;
        }
        fail("expected ',' or '}'");
      }
    }
    if (c == '[') {
      ++at;
      space();
      if (at < s.size() && s[at] == ']') {
        ++at;
        return;
      }
      for (std::size_t i = 0;; ++i) {
        value(prefix(std::to_string(i)), depth + 1);
        space();
        if (at < s.size() && s[at] == ',') {
          ++at;
          continue;
        }
        if (at < s.size() && s[at] == ']') {
          ++at;
          return;
        }
        fail("expected ',' or ']'");
      }
    }
    if (c == '"') {
      const std::string text = string_token();
      std::string quoted = "\"";
      for (const char ch : text) {
        if (ch == '"') quoted += '"';
        quoted += ch;
      }
      quoted += '"';
      cell(name, quoted);
      return;
    }
    const auto word = [&](std::string_view w) {
      if (s.substr(at, w.size()) != w) fail("unknown literal");
      at += w.size();
    };
    if (c == 't') {
      word("true");
      cell(name, "1");
    } else if (c == 'f') {
      word("false");
      cell(name, "0");
    } else if (c == 'n') {
      word("null");
      cell(name, "nan");
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      const std::size_t begin = at;
      ++at;
      while (at < s.size() && ((s[at] >= '0' && s[at] <= '9') || s[at] == '.' || s[at] == 'e' || s[at] == 'E' ||
                               s[at] == '+' || s[at] == '-'))
        ++at;
      std::string_view text = s.substr(begin, at - begin);
      double check = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), check);
      if (ec == std::errc::result_out_of_range && end == text.data() + text.size()) {
        // 1e999: infinity; 1e-999: zero.
        const bool tiny = text.find("e-") != std::string_view::npos || text.find("E-") != std::string_view::npos;
        cell(name, tiny ? "0" : (text.front() == '-' ? "-inf" : "inf"));
        return;
      }
      if (ec != std::errc{} || end != text.data() + text.size()) fail("bad number");
      cell(name, text);
    } else {
      fail("unexpected character");
    }
  }
};

}  // namespace

void flatten_json(std::string_view json, std::string& header, std::string& row, const std::string& what) {
  header.clear();
  row.clear();
  Flattener f{json, what, 0, header, row};
  f.space();
  if (f.at >= json.size() || json[f.at] != '{') f.fail("a message must be a JSON object");
  f.value("", 0);
  f.space();
  if (f.at != json.size()) f.fail("text after the object");
}

}  // namespace osprey::mcap
