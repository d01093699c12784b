#!/usr/bin/env python3
"""The tree's structural rules, checked by reading files (ctest `lint.tree`, label lint).

  1. Layers: nothing in include/, client/, service/ or python/ includes from bench/ or tests/ or
     climbs out of its folder with "../"; the core (include/dualpose) includes only dualpose/
     headers, Eigen and the standard library; a quoted include in client/ names a header of client/
     or include/ (or one generated from idl/), never one of service/; one in python/ (the module, a
     user of the client libraries) a header of its own folder, client/ or include/.
  2. Targets own their sources: no CMakeLists.txt compiles a .c/.cpp file of another folder
     (`${PROJECT_SOURCE_DIR}/<folder>/<file>.cpp`, `../...cpp`); code shared between targets is a library.
  3. Test files: every file under tests/ that defines GoogleTest cases is named *_test.cpp.
  4. The service's folders are libraries: service/<folder>/ holds source files only in folders, and
     a file there includes a header of service/ only from its own folder or from a folder its
     library DEPENDS on (`dualposed_library(<folder> DEPENDS ...)` in service/CMakeLists.txt and
     service/*/CMakeLists.txt: the build's declaration is the rule), always as "<folder>/<file>".

Usage: python3 tools/check_tree.py [--root DIR]   # exit 1 and one line per violation
       python3 tools/check_tree.py --self-test    # each rule catches a planted violation
"""

import argparse
import os
import re
import sys
import tempfile

SOURCE_SUFFIXES = (".c", ".h", ".cpp", ".hpp")
QUOTED = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
ANGLED = re.compile(r"^\s*#\s*include\s+<([^>]+)>", re.M)
FOREIGN_SOURCE = re.compile(r"(\$\{(?:PROJECT|CMAKE)_SOURCE_DIR\}/|\.\./)[^\s)\"]*\.(?:c|cc|cpp)\b")
TEST_CASE = re.compile(r"^\s*(?:TEST|TEST_F|TEST_P|TYPED_TEST)\s*\(", re.M)
# Headers generated at build time from idl/ (idlc: dualpose.h and the ROS 2 profile's
# <package>.h of idl/ros2; lcm-gen: dualpose/<type>_t.hpp).
GENERATED = re.compile(r"^(dualpose\.h|dualpose/\w+_t\.hpp|(builtin_interfaces|std_msgs|geometry_msgs|nav_msgs|tf2_msgs)\.h)$")


def files_under(root, top, suffixes):
    for folder, dirs, names in os.walk(os.path.join(root, top)):
        dirs.sort()
        for name in sorted(names):
            if name.endswith(suffixes):
                yield os.path.join(folder, name)


def read(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        return f.read()


DUALPOSED_LIBRARY = re.compile(r"dualposed_library\(\s*(\w+)((?:[^()]|\([^()]*\))*)\)", re.S)


def service_dependencies(root):
    """The DEPENDS of every dualposed_library() call: {folder: set of folders it may include}."""
    deps = {}
    for folder, dirs, names in os.walk(os.path.join(root, "service")):
        if "CMakeLists.txt" not in names:
            continue
        text = "\n".join(line.split("#", 1)[0] for line in read(os.path.join(folder, "CMakeLists.txt")).splitlines())
        for name, args in DUALPOSED_LIBRARY.findall(text):
            if name == "folder":  # the function's own definition
                continue
            words = args.split()
            allowed = set()
            if "DEPENDS" in words:
                for w in words[words.index("DEPENDS") + 1:]:
                    if w.isupper():
                        break
                    allowed.add(w)
            deps[name] = allowed
    return deps


def check_service(root, report):
    service = os.path.join(root, "service")
    if not os.path.isdir(service):
        return
    deps = service_dependencies(root)
    for name in sorted(os.listdir(service)):
        path = os.path.join(service, name)
        if os.path.isfile(path) and name.endswith(SOURCE_SUFFIXES):
            report(path, "a source file beside the service's folders: put it in the folder of the library it belongs to")
    for path in files_under(root, "service", SOURCE_SUFFIXES):
        rel = os.path.relpath(path, service).split(os.sep)
        if len(rel) < 2:
            continue
        own = rel[0]
        if own not in deps:
            report(path, f"service/{own}/ is no library: declare dualposed_library({own} ...) in service/CMakeLists.txt")
            continue
        for inc in QUOTED.findall(read(path)):
            first = inc.split("/", 1)[0]
            if "/" not in inc:
                if os.path.isfile(os.path.join(service, own, inc)):
                    report(path, f'#include "{inc}": name it "{own}/{inc}"')
                continue
            if first in deps and first != own and first not in deps[own]:
                report(path, f'#include "{inc}": service/{own}/ may include only {own}/'
                             + "".join(f", {d}/" for d in sorted(deps[own])) + " (its DEPENDS)")


def check(root):
    problems = []

    def report(path, message):
        problems.append(f"{os.path.relpath(path, root)}: {message}")

    for top in ("include", "client", "service", "python"):
        for path in files_under(root, top, SOURCE_SUFFIXES):
            text = read(path)
            for inc in QUOTED.findall(text):
                if inc.startswith("../") or "/../" in inc:
                    report(path, f'#include "{inc}" climbs out of its folder')
                elif re.match(r"(bench|tests)/", inc) or "/bench/" in inc or "/tests/" in inc:
                    report(path, f'#include "{inc}" reaches into bench/ or tests/')
                elif top == "include" and not inc.startswith("dualpose/"):
                    report(path, f'#include "{inc}": the core includes only dualpose/ headers')
                elif top in ("client", "python") and not GENERATED.match(inc):
                    here = os.path.dirname(path)
                    if not any(os.path.isfile(os.path.join(base, inc))
                               for base in (os.path.join(root, "client"), os.path.join(root, "include"), here)):
                        report(path, f'#include "{inc}" is not a header of {top}/, client/ or include/'
                               if top == "python" else f'#include "{inc}" is not a header of client/ or include/')
            if top == "include":
                for inc in ANGLED.findall(text):
                    if "/" in inc and not inc.startswith("Eigen/"):
                        report(path, f"#include <{inc}>: the core depends on Eigen and the standard library only")

    for folder, dirs, names in os.walk(root):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and not d.startswith("build"))
        if "CMakeLists.txt" in names:
            path = os.path.join(folder, "CMakeLists.txt")
            for number, line in enumerate(read(path).splitlines(), 1):
                code = line.split("#", 1)[0]
                for match in FOREIGN_SOURCE.finditer(code):
                    report(path, f"line {number}: compiles {match.group(0)}, a source of another folder "
                                 "(link the library that owns it)")

    for path in files_under(root, "tests", (".cpp",)):
        if TEST_CASE.search(read(path)) and not path.endswith("_test.cpp"):
            report(path, "defines test cases: name it *_test.cpp")
    check_service(root, report)
    return problems


def self_test():
    """Plants one violation of each rule in a scratch tree and expects each to be reported."""
    planted = {
        "client/cli/a.cpp": '#include "../../bench/motions.hpp"\n',
        "client/cli/b.cpp": '#include "bench/motions.hpp"\n',
        "client/cli/c.cpp": '#include "pipeline.hpp"\n',  # a service/ header
        "service/pipeline.hpp": "#pragma once\n",
        "service/lcm_x/bridge.cpp": '#include "dds_x/sink.hpp"\n#include "bridge.hpp"\n',  # a transport's neighbour
        "service/stray/y.cpp": "int y;\n",
        "include/dualpose/x.hpp": '#include "json/pose_json.hpp"\n#include <nlohmann/json.hpp>\n',
        "bench/CMakeLists.txt": "add_executable(b b.cpp ${PROJECT_SOURCE_DIR}/client/cli/process.cpp)\n",
        "tests/core/test_x.cpp": "TEST(X, Y) {}\n",
        "python/src/m.cpp": '#include "pipeline.hpp"\n',  # a service/ header
    }
    clean = {
        "client/cli/ok.cpp": '#include "cli/ok.hpp"\n#include "dualpose/pose.hpp"\n#include "dualpose/twist_t.hpp"\n',
        "client/cli/ok.hpp": "#pragma once\n",
        "include/dualpose/pose.hpp": '#include <Eigen/Core>\n#include <cmath>\n#include "dualpose/x.hpp"\n',
        "tests/core/ok_test.cpp": "TEST(X, Z) {}\n",
        "tests/integration/harness.cpp": "int helper() { return 0; }\n",
        "python/src/ok.cpp": '#include "ok.hpp"\n#include "cli/ok.hpp"\n#include "dualpose/pose.hpp"\n',
        "python/src/ok.hpp": "#pragma once\n",
        "client/CMakeLists.txt": "add_library(l STATIC ${CMAKE_CURRENT_SOURCE_DIR}/cli/ok.cpp)  # ../x.cpp\n",
        "service/CMakeLists.txt": "dualposed_library(core)\ndualposed_library(dds_x DEPENDS core LIBS a)\n"
                                  "dualposed_library(lcm_x DEPENDS core)\n",
        "service/dds_x/sink.hpp": '#include "core/p.hpp"\n#include "dds/pubsub.hpp"\n',
        "service/lcm_x/bridge.hpp": '#include "core/p.hpp"\n',
        "service/core/p.hpp": "#pragma once\n",
    }
    with tempfile.TemporaryDirectory() as root:
        for rel, text in {**planted, **clean}.items():
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w", encoding="utf-8") as f:
                f.write(text)
        problems = check(root)
    expected = ["client/cli/a.cpp", "client/cli/b.cpp", "client/cli/c.cpp", "include/dualpose/x.hpp: #include \"json",
                "include/dualpose/x.hpp: #include <nlohmann", "bench/CMakeLists.txt", "tests/core/test_x.cpp",
                "service/pipeline.hpp", "service/lcm_x/bridge.cpp: #include \"dds_x",
                "service/lcm_x/bridge.cpp: #include \"bridge.hpp\"", "service/stray/y.cpp", "python/src/m.cpp"]
    missed = [e for e in expected if not any(p.startswith(e) for p in problems)]
    wrong = [p for p in problems if not any(p.startswith(e) for e in expected)]
    for m in missed:
        print(f"check_tree self-test: not caught: {m}", file=sys.stderr)
    for w in wrong:
        print(f"check_tree self-test: reported a clean file: {w}", file=sys.stderr)
    return 1 if missed or wrong else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    parser.add_argument("--self-test", action="store_true")
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    problems = check(os.path.abspath(args.root))
    for p in problems:
        print(f"check_tree: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
