#!/usr/bin/env bash
# lcm-spy and lcm-logplayer-gui with heave's message types on the classpath (docs/monitor.md §5).
#   scripts/spy.sh [URL]                lcm-spy on URL (default udpm://239.255.76.67:7667?ttl=0)
#   scripts/spy.sh --log RUN_DIR [URL]  lcm-logplayer-gui on RUN_DIR/events.lcmlog, playing to URL,
#                                       with lcm-spy listening there
#   scripts/spy.sh --classpath          print the classpath (lcm.jar, jchart2d, heave_lcmtypes.jar)
# The jar is the build's target heave_lcmtypes_jar: HEAVE_BUILD=DIR picks the build (default the
# first of build/default and build/ci that has it), HEAVE_LCMTYPES_JAR=FILE a jar directly.
set -euo pipefail
cd "$(dirname "$0")/.."

DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0"
LCM_JAR=/usr/share/java/lcm.jar
CHART_JAR=/usr/share/java/jchart2d.jar  # lcm-spy's plots (Debian's libjchart2d-java)

usage() { sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

find_jar() {
  if [[ -n ${HEAVE_LCMTYPES_JAR:-} ]]; then
    [[ -f $HEAVE_LCMTYPES_JAR ]] || { echo "spy.sh: HEAVE_LCMTYPES_JAR=$HEAVE_LCMTYPES_JAR: no such file" >&2; exit 1; }
    echo "$HEAVE_LCMTYPES_JAR"
    return
  fi
  local dirs=("${HEAVE_BUILD:-}")
  [[ -n ${HEAVE_BUILD:-} ]] || dirs=(build/default build/ci)
  for d in "${dirs[@]}"; do
    [[ -f $d/lcmtypes/heave_lcmtypes.jar ]] && { echo "$d/lcmtypes/heave_lcmtypes.jar"; return; }
  done
  echo "spy.sh: no heave_lcmtypes.jar in ${dirs[*]}: build it (cmake --build ${dirs[0]} --target heave_lcmtypes_jar;" \
       "it needs default-jdk-headless and liblcm-java, scripts/setup.sh)" >&2
  exit 1
}

classpath() {
  [[ -f $LCM_JAR ]] || { echo "spy.sh: $LCM_JAR missing (Debian's liblcm-java)" >&2; exit 1; }
  local cp="$LCM_JAR:$(find_jar)"
  [[ -f $CHART_JAR ]] && cp="$cp:$CHART_JAR"
  echo "$cp"
}

case "${1:-}" in
  -h | --help) usage ;;
  --classpath) classpath ;;
  --log)
    [[ $# -ge 2 ]] || usage
    log="$2/events.lcmlog"
    [[ -f $log ]] || { echo "spy.sh: $log: no event log (give a run directory of heave learn or heave demo)" >&2; exit 1; }
    url=${3:-$DEFAULT_URL}
    cp=$(classpath)
    java -Djava.net.preferIPv4Stack=true -cp "$cp" lcm.spy.Spy --lcm-url="$url" &
    spy=$!
    trap 'kill $spy 2>/dev/null || true' EXIT
    java -Djava.net.preferIPv4Stack=true -cp "$cp" lcm.logging.LogPlayer --lcm-url="$url" "$log"
    ;;
  -*) usage ;;
  *)
    url=${1:-$DEFAULT_URL}
    exec java -Djava.net.preferIPv4Stack=true -cp "$(classpath)" lcm.spy.Spy --lcm-url="$url"
    ;;
esac
