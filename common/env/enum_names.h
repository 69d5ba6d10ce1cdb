// An enum's values by name, for the kinds a config or flag names (env, reward): the table
// spells each name once, and both the parser and the name function read it.
#ifndef CAMRL_COMMON_ENV_ENUM_NAMES_H_
#define CAMRL_COMMON_ENV_ENUM_NAMES_H_

#include <cstddef>
#include <string>

#include "common/status.h"

namespace camrl::env {

template <typename Enum>
struct EnumName {
  Enum value;
  const char* name;
};

// The value named `name`, or InvalidArgument "unknown <what> '<name>' (expected a, b or c)"
// listing the names in the table's order.
template <typename Enum, std::size_t N>
StatusOr<Enum> ParseEnumName(const EnumName<Enum> (&names)[N], const char* what, const std::string& name) {
  std::string expected;
  for (std::size_t i = 0; i < N; ++i) {
    if (name == names[i].name) return names[i].value;
    expected += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(names[i].name);
  }
  return InvalidArgumentError("unknown " + std::string(what) + " '" + name + "' (expected " + expected + ")");
}

// The name of `value`, or "?" when the table lacks it.
template <typename Enum, std::size_t N>
const char* EnumNameOf(const EnumName<Enum> (&names)[N], Enum value) {
  for (const EnumName<Enum>& n : names)
    if (n.value == value) return n.name;
  return "?";
}

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_ENUM_NAMES_H_
