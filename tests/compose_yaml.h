// A restricted YAML reader for the subset deploy/docker/docker-compose.yml is written in, so
// the compose file can be checked without Docker or a YAML library:
//   block maps ("key: value", "key:" + a more indented block), block lists ("- item",
//   "- key: value" starting a map), flow lists of scalars (["a", "b"]), plain scalars and
//   "double-quoted" / 'single-quoted' scalars, comments (# ...), blank lines.
// Not supported (refused with the line number, never misread): anchors and aliases (&, *),
// tags (!), block scalars (|, >), flow maps ({...}), tabs for indentation, multi-document
// streams. Also: compose's "${VAR:-default}" interpolation (Interpolate).
#ifndef CAMRL_TESTS_COMPOSE_YAML_H_
#define CAMRL_TESTS_COMPOSE_YAML_H_

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"

namespace camrl::tests {

struct YamlNode {
  enum class Kind { kScalar, kMap, kList };
  Kind kind = Kind::kScalar;
  std::string scalar;
  std::vector<std::pair<std::string, YamlNode>> map;  // in file order
  std::vector<YamlNode> list;

  bool is_map() const { return kind == Kind::kMap; }
  bool is_list() const { return kind == Kind::kList; }
  bool is_scalar() const { return kind == Kind::kScalar; }
  // The value of `key` in a map; nullptr when absent or not a map.
  const YamlNode* Find(const std::string& key) const;
  // Path lookup: Find("a")->Find("b")... ; nullptr when any step is missing.
  const YamlNode* At(const std::vector<std::string>& path) const;
  // A list of scalars as strings (a scalar gives one element); empty otherwise.
  std::vector<std::string> Strings() const;
};

StatusOr<YamlNode> ParseYaml(const std::string& text, const std::string& name);
StatusOr<YamlNode> ParseYamlFile(const std::string& path);

// Compose interpolation: ${VAR}, ${VAR:-default} and $$ (a literal $) with VAR from `vars`
// (unset and no default: an error, as compose warns and substitutes "").
StatusOr<std::string> Interpolate(const std::string& s, const std::map<std::string, std::string>& vars);

}  // namespace camrl::tests

#endif  // CAMRL_TESTS_COMPOSE_YAML_H_
