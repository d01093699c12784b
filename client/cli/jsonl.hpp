#pragma once
/// @file cli/jsonl.hpp
/// The JSON-lines loop shared by the subcommands (docs/protocol.md §CLI): read one JSON object a
/// line, hand it to a handler, print the handler's result as one line; a line that fails (bad
/// JSON, not an object, or the handler throws) prints {"error":"..."} on stdout and
/// "dualpose <tool>: line N: ..." on stderr, and the loop goes on. Blank lines are skipped.

#include <functional>
#include <iosfwd>
#include <optional>
#include <string_view>

#include "json/json_fwd.hpp"

namespace dualpose::cli {

/// Maps one input object to its output line; std::nullopt prints nothing for that line.
/// Throw (dualpose::json::InputError or any std::exception) to fail the line.
using LineHandler = std::function<std::optional<json::Json>(const json::Json& input)>;

/// Runs `handler` over every line of `in`; returns 0 when every line succeeded, else 1.
/// Output is flushed after each line, so that the tool works in a live pipe.
int run_json_lines(std::istream& in, std::ostream& out, std::ostream& err, std::string_view tool,
                   const LineHandler& handler);

/// run_json_lines on stdin/stdout/stderr, then throws CLI::RuntimeError(1) if a line failed:
/// what a subcommand's callback calls.
void run_json_lines_or_fail(std::string_view tool, const LineHandler& handler);

/// One input object that did not come from a line of text (e.g. a recorded message): handled and
/// reported exactly as a line of run_json_lines is, `where` standing in for "line N"; an input
/// {"error": "..."} fails at once with that message. Returns whether it succeeded.
bool run_json_input(const json::Json& input, std::ostream& out, std::ostream& err, std::string_view tool,
                    std::string_view where, const LineHandler& handler);

}  // namespace dualpose::cli
