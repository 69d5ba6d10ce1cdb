#include "tests/compose_yaml.h"

#include <fstream>
#include <sstream>

namespace camrl::tests {
namespace {

struct Line {
  int number;  // 1-based
  int indent;
  std::string text;  // without indentation and comment, right-trimmed
};

class Parser {
 public:
  Parser(std::vector<Line> lines, std::string name) : lines_(std::move(lines)), name_(std::move(name)) {}

  StatusOr<YamlNode> Document() {
    if (lines_.empty()) return YamlNode{YamlNode::Kind::kMap, "", {}, {}};
    CAMRL_ASSIGN_OR_RETURN(YamlNode n, Block(lines_[0].indent));
    if (pos_ < lines_.size()) return Error(lines_[pos_], "unexpected indentation");
    return n;
  }

 private:
  Status Error(const Line& l, const std::string& what) const {
    return InvalidArgumentError(name_ + ":" + std::to_string(l.number) + ": " + what);
  }

  static bool IsListItem(const std::string& t) { return t == "-" || t.rfind("- ", 0) == 0; }

  StatusOr<YamlNode> Block(int indent) {
    return IsListItem(lines_[pos_].text) ? List(indent) : Map(indent, "");
  }

  // Map entries at `indent`; `first` (when non-empty) is an entry text already split off a
  // "- key: value" list item.
  StatusOr<YamlNode> Map(int indent, std::string first) {
    YamlNode node;
    node.kind = YamlNode::Kind::kMap;
    bool use_first = !first.empty();
    while (use_first || (pos_ < lines_.size() && lines_[pos_].indent == indent && !IsListItem(lines_[pos_].text))) {
      const Line& l = use_first ? lines_[pos_ - 1] : lines_[pos_];
      const std::string text = use_first ? first : l.text;
      if (!use_first) ++pos_;
      use_first = false;
      const auto colon = KeyColon(text);
      if (colon == std::string::npos) return Error(l, "expected 'key: value'");
      CAMRL_ASSIGN_OR_RETURN(std::string key, Scalar(l, text.substr(0, colon)));
      for (const auto& [k, v] : node.map) {
        if (k == key) return Error(l, "duplicate key '" + key + "'");
      }
      std::string rest = Trim(text.substr(colon + 1));
      YamlNode value;
      if (rest.empty()) {
        if (pos_ < lines_.size() && (lines_[pos_].indent > indent ||
                                     (lines_[pos_].indent == indent && IsListItem(lines_[pos_].text)))) {
          CAMRL_ASSIGN_OR_RETURN(value, Block(lines_[pos_].indent));
        }
      } else {
        CAMRL_ASSIGN_OR_RETURN(value, Inline(l, rest));
      }
      node.map.emplace_back(key, std::move(value));
    }
    if (pos_ < lines_.size() && lines_[pos_].indent > indent) return Error(lines_[pos_], "unexpected indentation");
    return node;
  }

  StatusOr<YamlNode> List(int indent) {
    YamlNode node;
    node.kind = YamlNode::Kind::kList;
    while (pos_ < lines_.size() && lines_[pos_].indent == indent && IsListItem(lines_[pos_].text)) {
      const Line& l = lines_[pos_++];
      const std::string rest = Trim(l.text.substr(1));
      if (rest.empty()) {
        if (pos_ >= lines_.size() || lines_[pos_].indent <= indent) return Error(l, "empty list item");
        CAMRL_ASSIGN_OR_RETURN(YamlNode item, Block(lines_[pos_].indent));
        node.list.push_back(std::move(item));
      } else if (rest[0] != '"' && rest[0] != '\'' && rest[0] != '[' && KeyColon(rest) != std::string::npos) {
        // "- key: value": a map whose further keys sit at the item's text column.
        const int item_indent = indent + static_cast<int>(l.text.size() - Trim(l.text.substr(1)).size());
        CAMRL_ASSIGN_OR_RETURN(YamlNode item, Map(item_indent, rest));
        node.list.push_back(std::move(item));
      } else {
        CAMRL_ASSIGN_OR_RETURN(YamlNode item, Inline(l, rest));
        node.list.push_back(std::move(item));
      }
    }
    return node;
  }

  StatusOr<YamlNode> Inline(const Line& l, const std::string& rest) {
    YamlNode n;
    if (rest[0] == '[') {
      if (rest.back() != ']') return Error(l, "a flow list must end on its line with ']'");
      n.kind = YamlNode::Kind::kList;
      const std::string body = rest.substr(1, rest.size() - 2);
      std::size_t i = 0;
      while (i < body.size()) {
        while (i < body.size() && body[i] == ' ') ++i;
        if (i >= body.size()) break;
        std::size_t end = i;
        if (body[i] == '"' || body[i] == '\'') {
          const char q = body[i];
          for (end = i + 1; end < body.size() && body[end] != q; ++end) {
            if (q == '"' && body[end] == '\\') ++end;
          }
          if (end >= body.size()) return Error(l, "unterminated quoted string");
          ++end;
        } else {
          while (end < body.size() && body[end] != ',') ++end;
        }
        YamlNode item;
        CAMRL_ASSIGN_OR_RETURN(item.scalar, Scalar(l, body.substr(i, end - i)));
        n.list.push_back(std::move(item));
        i = end;
        while (i < body.size() && body[i] == ' ') ++i;
        if (i < body.size() && body[i] != ',') return Error(l, "expected ',' in flow list");
        ++i;
      }
      return n;
    }
    CAMRL_ASSIGN_OR_RETURN(n.scalar, Scalar(l, rest));
    return n;
  }

  StatusOr<std::string> Scalar(const Line& l, std::string s) {
    s = Trim(s);
    if (s.empty()) return std::string();
    const char c = s[0];
    if (c == '&' || c == '*' || c == '!' || c == '|' || c == '>' || c == '{') {
      return Error(l, std::string("unsupported YAML ('") + c + "': anchors, aliases, tags, block scalars, flow maps)");
    }
    if (c == '"' || c == '\'') {
      if (s.size() < 2 || s.back() != c) return Error(l, "unterminated quoted string");
      std::string out;
      for (std::size_t i = 1; i + 1 < s.size(); ++i) {
        if (c == '"' && s[i] == '\\' && i + 2 < s.size()) {
          ++i;
          out += s[i] == 'n' ? '\n' : s[i] == 't' ? '\t' : s[i];
        } else if (c == '\'' && s[i] == '\'' && i + 2 < s.size() && s[i + 1] == '\'') {
          out += '\'';
          ++i;
        } else {
          out += s[i];
        }
      }
      return out;
    }
    return s;
  }

  // Position of the ':' that ends a key (followed by space or end), outside quotes.
  static std::size_t KeyColon(const std::string& t) {
    char quote = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (quote) {
        if (t[i] == quote) quote = 0;
      } else if (t[i] == '"' || t[i] == '\'') {
        if (i == 0) quote = t[i];
      } else if (t[i] == '[') {
        return std::string::npos;
      } else if (t[i] == ':' && (i + 1 == t.size() || t[i + 1] == ' ')) {
        return i;
      }
    }
    return std::string::npos;
  }

  static std::string Trim(const std::string& s) {
    const auto b = s.find_first_not_of(' ');
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(' ') - b + 1);
  }

  std::vector<Line> lines_;
  std::string name_;
  std::size_t pos_ = 0;
};

// Strips a comment: '#' at the start or after a space, outside quotes.
std::string StripComment(const std::string& s) {
  char quote = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (quote) {
      if (s[i] == quote) quote = 0;
    } else if (s[i] == '"' || s[i] == '\'') {
      quote = s[i];
    } else if (s[i] == '#' && (i == 0 || s[i - 1] == ' ')) {
      return s.substr(0, i);
    }
  }
  return s;
}

}  // namespace

const YamlNode* YamlNode::Find(const std::string& key) const {
  if (!is_map()) return nullptr;
  for (const auto& [k, v] : map) {
    if (k == key) return &v;
  }
  return nullptr;
}

const YamlNode* YamlNode::At(const std::vector<std::string>& path) const {
  const YamlNode* n = this;
  for (const auto& k : path) {
    n = n->Find(k);
    if (n == nullptr) return nullptr;
  }
  return n;
}

std::vector<std::string> YamlNode::Strings() const {
  if (is_scalar()) return {scalar};
  std::vector<std::string> out;
  if (!is_list()) return out;
  for (const auto& n : list) {
    if (!n.is_scalar()) return {};
    out.push_back(n.scalar);
  }
  return out;
}

StatusOr<YamlNode> ParseYaml(const std::string& text, const std::string& name) {
  std::vector<Line> lines;
  std::istringstream in(text);
  std::string raw;
  int number = 0;
  while (std::getline(in, raw)) {
    ++number;
    if (raw == "---" || raw == "...") {
      return InvalidArgumentError(name + ":" + std::to_string(number) + ": multi-document YAML is not supported");
    }
    std::string s = StripComment(raw);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
    if (s.empty()) continue;
    const auto first = s.find_first_not_of(' ');
    if (s[first] == '\t') return InvalidArgumentError(name + ":" + std::to_string(number) + ": tab in indentation");
    lines.push_back({number, static_cast<int>(first), s.substr(first)});
  }
  return Parser(std::move(lines), name).Document();
}

StatusOr<YamlNode> ParseYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot read");
  std::stringstream s;
  s << in.rdbuf();
  return ParseYaml(s.str(), path);
}

StatusOr<std::string> Interpolate(const std::string& s, const std::map<std::string, std::string>& vars) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '$') {
      out += s[i];
      continue;
    }
    if (i + 1 < s.size() && s[i + 1] == '$') {
      out += '$';
      ++i;
      continue;
    }
    if (i + 1 >= s.size() || s[i + 1] != '{') return InvalidArgumentError("'" + s + "': use ${VAR} or $$");
    const auto close = s.find('}', i);
    if (close == std::string::npos) return InvalidArgumentError("'" + s + "': unterminated ${");
    const std::string body = s.substr(i + 2, close - i - 2);
    const auto dflt = body.find(":-");
    const std::string var = body.substr(0, dflt);
    auto it = vars.find(var);
    if (it != vars.end() && !it->second.empty()) {
      out += it->second;
    } else if (dflt != std::string::npos) {
      out += body.substr(dflt + 2);
    } else {
      return InvalidArgumentError("'" + s + "': ${" + var + "} is unset and has no default");
    }
    i = close;
  }
  return out;
}

}  // namespace camrl::tests
