#include "raycast/error.hpp"

#include <fmt/format.h>

namespace raycast {

namespace {
std::string located(const FileLoc& loc, const std::string& message) {
  if (loc.file.empty()) return message;
  if (loc.line <= 0) return fmt::format("{}: {}", loc.file, message);
  return fmt::format("{}:{}:{}: {}", loc.file, loc.line, loc.column, message);
}
}  // namespace

Error::Error(FileLoc loc, const std::string& message)
    : std::runtime_error(located(loc, message)), loc_(std::move(loc)), message_(message) {}

Error::Error(const std::string& message) : std::runtime_error(message), message_(message) {}

}  // namespace raycast
