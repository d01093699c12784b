#!/usr/bin/env bash
# lcm-spy with the dualpose LCM types, so that it decodes every DUALPOSE_* channel.
# Debian's /usr/bin/lcm-spy cannot be used as is: it passes -Xincgc, which JDK 9+ rejects, and its
# -cp replaces $CLASSPATH, so it never sees our jar. This starts the same main class itself.
# Usage: bash tools/lcm-spy.sh [--lcm-url=URL]      (BUILD_DIR=build by default)
# Networked: for the default multicast URL run it where the publishers run (e.g. tools/netns.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
jar="${BUILD_DIR:-build}/share/java/dualpose_lcm.jar"
[ -f "$jar" ] || { echo "lcm-spy.sh: $jar not found; build first (cmake --build build)" >&2; exit 1; }
cp="$jar:/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar${CLASSPATH:+:$CLASSPATH}"
exec java -Djava.net.preferIPv4Stack=true -Xmx128m -cp "$cp" lcm.spy.Spy "$@"
