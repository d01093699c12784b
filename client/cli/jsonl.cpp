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

/// Prints the failure of one input: {"error":..} on `out`, "dualpose TOOL: WHERE: ..." on `err`.
void report_failure(std::ostream& out, std::ostream& err, std::string_view tool, std::string_view where,
                    const std::string& message) {
  out << line_of(json::Json{{"error", message}}) << '\n' << std::flush;
  err << "dualpose " << tool << ": " << where << ": " << message << '\n';
}

/// Runs the handler over one parsed input; the failure's message, or "" when it succeeded.
std::string handle(const json::Json& input, std::ostream& out, const LineHandler& handler) {
  try {
    if (!input.is_object()) throw json::InputError(std::string("expected a JSON object, got ") + input.type_name());
    if (const std::optional<json::Json> result = handler(input)) out << line_of(*result) << '\n' << std::flush;
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}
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
    if (message.empty()) message = handle(input, out, handler);
    if (message.empty()) continue;
    failed = true;
    report_failure(out, err, tool, "line " + std::to_string(number), message);
  }
  return failed ? 1 : 0;
}

bool run_json_input(const json::Json& input, std::ostream& out, std::ostream& err, std::string_view tool,
                    std::string_view where, const LineHandler& handler) {
  const std::string message =
      input.is_object() && input.contains("error") ? input.at("error").get<std::string>() : handle(input, out, handler);
  if (message.empty()) return true;
  report_failure(out, err, tool, where, message);
  return false;
}

void run_json_lines_or_fail(std::string_view tool, const LineHandler& handler) {
  if (const int status = run_json_lines(std::cin, std::cout, std::cerr, tool, handler)) throw CLI::RuntimeError(status);
}

}  // namespace dualpose::cli
