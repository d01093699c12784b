#include "cli/jsonl.hpp"

#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

namespace dualpose::cli {

namespace {
/// One line of output; invalid UTF-8 (possible in a parse error's excerpt of the input) is replaced.
std::string line_of(const json::Json& value) {
  return value.dump(-1, ' ', false, json::Json::error_handler_t::replace);
}
bool blank(const std::string& line) { return line.find_first_not_of(" \t\r") == std::string::npos; }
}  // namespace

int run_json_lines(std::istream& in, std::ostream& out, std::ostream& err, std::string_view tool,
                   const LineHandler& handler) {
  bool failed = false;
  std::string line;
  for (long long number = 1; std::getline(in, line); ++number) {
    if (blank(line)) continue;
    std::string message;
    json::Json input;
    try {
      input = json::Json::parse(line);  // parse_error, or out_of_range for an overflowing number
    } catch (const json::Json::exception& e) {
      message = std::string("invalid JSON: ") + e.what();
    }
    if (message.empty()) {
      try {
        if (!input.is_object()) throw json::InputError(std::string("expected a JSON object, got ") + input.type_name());
        if (const std::optional<json::Json> result = handler(input)) out << line_of(*result) << '\n' << std::flush;
        continue;
      } catch (const std::exception& e) {
        message = e.what();
      }
    }
    failed = true;
    out << line_of(json::Json{{"error", message}}) << '\n' << std::flush;
    err << "dualpose " << tool << ": line " << number << ": " << message << '\n';
  }
  return failed ? 1 : 0;
}

void run_json_lines_or_fail(std::string_view tool, const LineHandler& handler) {
  if (const int status = run_json_lines(std::cin, std::cout, std::cerr, tool, handler)) throw CLI::RuntimeError(status);
}

}  // namespace dualpose::cli
