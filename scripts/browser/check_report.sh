#!/usr/bin/env bash
# The 3-D viewer of report.html in a real browser (headless Chromium, Debian's `chromium`).
#
# usage: scripts/browser/check_report.sh [--gallery DIR]
#
# Builds `hrc` (release, reusing the workspace's build), writes the default report (`hrc run`)
# and the Panda one (`hrc run scenarios/panda_handover.toml`), and runs check_report.mjs on both:
# screenshots at t = 0 and at the end, the canvas not blank, the frames differing where the arm
# moved, and no network request. Screenshots go to DIR (default: a temporary folder, printed);
# `--gallery docs/gallery` refreshes the committed ones.
#
# Installs what it needs: chromium with apt-get when /usr/bin/chromium is missing (prints
# "skipped: <reason>" and exits 0 only when that install is impossible), and playwright-core from
# package-lock.json with `npm ci` (the driver only; it uses the system Chromium).
# Exit status: 0 when every check passed (or skipped), 1 on a failed check or a failed step.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
gallery="$work/screenshots"
while [ $# -gt 0 ]; do
  case "$1" in
    --gallery) gallery="$(mkdir -p "$2" && cd "$2" && pwd)"; shift 2 ;;
    *) echo "check_report.sh: unknown argument $1 (expected --gallery DIR)" >&2; exit 1 ;;
  esac
done

chromium_bin="${CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$chromium_bin" ]; then
  echo "check_report.sh: installing chromium (apt-get)"
  if ! { apt-get update -q >"$work/apt.log" 2>&1 &&
         DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium >>"$work/apt.log" 2>&1; }; then
    echo "skipped: chromium cannot be installed (apt-get failed: $(tail -n 1 "$work/apt.log"))"
    exit 0
  fi
  if [ ! -x "$chromium_bin" ]; then
    echo "skipped: chromium cannot be installed (no $chromium_bin after apt-get install chromium)"
    exit 0
  fi
fi
command -v node >/dev/null || { echo "check_report.sh: node is missing (needed for the driver)" >&2; exit 1; }

if [ ! -d "$here/node_modules/playwright-core" ]; then
  (cd "$here" && npm ci --no-audit --no-fund --silent)
fi

hrc="${HRC_BIN:-}"
if [ -z "$hrc" ]; then
  # HRC_PREBUILT=1: the caller built it (.ci/run does, once, before the lanes).
  [ "${HRC_PREBUILT:-}" = 1 ] || (cd "$root" && cargo build --release --quiet --bin hrc)
  hrc="$root/target/release/hrc"
fi
(cd "$root" && "$hrc" run --quiet --out "$work/default")
(cd "$root" && "$hrc" run --quiet scenarios/panda_handover.toml --out "$work/panda")
for r in default panda; do
  echo "report $r: $(wc -c <"$work/$r/report.html") bytes"
done

CHROMIUM="$chromium_bin" node "$here/check_report.mjs" --out "$gallery" \
  default="$work/default/report.html" panda="$work/panda/report.html"
