#include "common/tb/csv_tail.h"

#include <cstdlib>
#include <fstream>
#include <vector>

namespace camrl::tb {
namespace {

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
}

}  // namespace

std::optional<double> LastCsvNumber(const std::string& path, const std::string& column) {
  std::ifstream in(path, std::ios::binary);
  std::string header;
  if (!in || !std::getline(in, header) || in.eof()) return std::nullopt;
  const std::vector<std::string> names = Split(header);
  std::size_t index = names.size();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == column) index = i;
  }
  if (index == names.size()) return std::nullopt;

  const std::streamoff data_start = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  constexpr std::streamoff kTail = 64 * 1024;
  const std::streamoff start = end - data_start > kTail ? end - kTail : data_start;
  std::string tail(static_cast<std::size_t>(end - start), '\0');
  in.seekg(start);
  if (!in.read(tail.data(), static_cast<std::streamsize>(tail.size()))) return std::nullopt;

  // Complete lines only, newest first; the first may be cut by the 64 KiB window.
  std::size_t stop = tail.rfind('\n');
  while (stop != std::string::npos && stop > 0) {
    const std::size_t prev = tail.rfind('\n', stop - 1);
    if (prev == std::string::npos && start != data_start) break;  // cut by the window
    const std::size_t from = prev == std::string::npos ? 0 : prev + 1;
    const std::vector<std::string> fields = Split(tail.substr(from, stop - from));
    if (index < fields.size() && !fields[index].empty()) {
      char* parsed_end = nullptr;
      const double v = std::strtod(fields[index].c_str(), &parsed_end);
      if (parsed_end != nullptr && *parsed_end == '\0') return v;
    }
    if (prev == std::string::npos) break;
    stop = prev;
  }
  return std::nullopt;
}

}  // namespace camrl::tb
