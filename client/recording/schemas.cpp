#include "recording/schemas.hpp"

#include <functional>
#include <regex>
#include <set>
#include <stdexcept>
#include <vector>

#include "recording/embedded_text.hpp"

namespace dualpose::recording {

std::string_view embedded_text(std::string_view path) {
  for (const EmbeddedText& t : embedded_texts())
    if (t.path == path) return t.text;
  throw std::logic_error("recording: " + std::string(path) + " was not compiled in");
}

namespace {

/// One top-level definition of an IDL module: its name, its text (annotations included) and
/// the identifiers its body names.
struct Definition {
  std::string name;
  std::string text;
  std::set<std::string> uses;
};

std::string without_comments(std::string_view idl) {
  std::string out;
  for (std::size_t i = 0; i < idl.size(); ++i) {
    if (idl.compare(i, 2, "//") == 0) {
      i = idl.find('\n', i);
      if (i == std::string_view::npos) break;
    }
    out += idl[i];
  }
  return out;
}

/// The struct and enum definitions of idl/dualpose.idl, in the file's order.
std::vector<Definition> dualpose_definitions() {
  const std::string idl = without_comments(embedded_text("idl/dualpose.idl"));
  static const std::regex start(R"(((?:@\w+\s+)*)(struct|enum)\s+(\w+)\s*\{)");
  static const std::regex word(R"([A-Za-z_]\w*)");
  std::vector<Definition> out;
  for (auto it = std::sregex_iterator(idl.begin(), idl.end(), start); it != std::sregex_iterator(); ++it) {
    const std::size_t begin = static_cast<std::size_t>(it->position(0));
    const std::size_t body = begin + static_cast<std::size_t>(it->length(0));
    const std::size_t end = idl.find("};", body);
    if (end == std::string::npos) throw std::logic_error("idl/dualpose.idl: unterminated " + (*it)[3].str());
    Definition d{(*it)[3].str(), idl.substr(begin, end + 2 - begin), {}};
    const std::string members = idl.substr(body, end - body);
    for (auto w = std::sregex_iterator(members.begin(), members.end(), word); w != std::sregex_iterator(); ++w)
      d.uses.insert(w->str());
    out.push_back(std::move(d));
  }
  return out;
}

const std::set<std::string>& ros2_primitives() {
  // rosbag2's list (rosbag2_cpp, local_message_definition_source.cpp)
  static const std::set<std::string> kPrimitives{"bool",  "byte",   "char",  "float32", "float64", "int8",   "uint8",
                                                 "int16", "uint16", "int32", "uint32",  "int64",   "uint64", "string"};
  return kPrimitives;
}

/// "pkg/Name" or "pkg/msg/Name" -> the .msg file's text.
std::string_view msg_text(const std::string& type) {
  const std::size_t first = type.find('/');
  const std::size_t last = type.rfind('/');
  if (first == std::string::npos) throw std::invalid_argument("not a ROS 2 message type: " + type);
  const std::string path = "idl/ros2/msg/" + type.substr(0, first) + "/msg/" + type.substr(last + 1) + ".msg";
  for (const EmbeddedText& t : embedded_texts())
    if (t.path == path) return t.text;
  throw std::invalid_argument("no ROS 2 definition of " + type + " in idl/ros2/msg");
}

std::set<std::string> msg_dependencies(const std::string& text, const std::string& package) {
  static const std::regex field(R"((?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+)");
  std::set<std::string> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), field); it != std::sregex_iterator(); ++it) {
    const std::string type = (*it)[1].str();
    if (ros2_primitives().count(type) != 0) continue;
    out.insert(type.find('/') == std::string::npos ? package + "/" + type : type);
  }
  return out;
}

}  // namespace

std::string omgidl_schema(std::string_view type) {
  const std::size_t sep = type.rfind("::");
  const std::string name(sep == std::string_view::npos ? type : type.substr(sep + 2));
  if (type.substr(0, sep) != "dualpose::msg") throw std::invalid_argument("not a dualpose type: " + std::string(type));
  const std::vector<Definition> defs = dualpose_definitions();
  std::set<std::string> needed;
  const std::function<void(const std::string&)> need = [&](const std::string& n) {
    for (const Definition& d : defs)
      if (d.name == n && needed.insert(n).second)
        for (const std::string& u : d.uses) need(u);
  };
  need(name);
  if (needed.empty()) throw std::invalid_argument("idl/dualpose.idl defines no " + std::string(type));
  std::string out = "module dualpose {\nmodule msg {\n";
  for (const Definition& d : defs)
    if (needed.count(d.name) != 0) out += d.text + "\n";
  return out + "};\n};\n";
}

std::string ros2msg_schema(std::string_view type) {
  std::set<std::string> seen;
  const std::function<std::string(const std::string&)> text_of = [&](const std::string& t) {
    std::string out(msg_text(t));
    const std::string package = t.substr(0, t.find('/'));
    for (const std::string& dep : msg_dependencies(out, package))
      if (seen.insert(dep).second) out += "\n" + std::string(80, '=') + "\nMSG: " + dep + "\n" + text_of(dep);
    return out;
  };
  return text_of(std::string(type));
}

const std::string& frame_transforms_schema() {
  static const std::string schema(embedded_text("client/recording/schemas/FrameTransforms.json"));
  return schema;
}

}  // namespace dualpose::recording
