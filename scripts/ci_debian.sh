#!/usr/bin/env bash
# CI's Debian packages, installed in one apt-get call before any step that needs them (.ci/run):
# valgrind (scripts/instructions.sh, scripts/cpp_ci.sh), cmake, g++, make, pkg-config and binutils
# (scripts/cpp_ci.sh), chromium (scripts/browser/check_report.sh), slurm-wlm and munge
# (scripts/slurm/selftest.sh). One call up front, because .ci/run runs those steps in two lanes at
# once and two apt-get runs at once fail on dpkg's lock. Nothing is run when everything is there.
# Each of those scripts still installs what it misses when run alone.
set -euo pipefail
need=()
have() { command -v "$1" >/dev/null 2>&1; }
have valgrind || need+=(valgrind)
have cmake || need+=(cmake)
have g++ || need+=(g++)
have make || need+=(make)
have pkg-config || need+=(pkg-config)
have readelf || need+=(binutils)
[ -x "${CHROMIUM:-/usr/bin/chromium}" ] || need+=(chromium)
{ have slurmctld && have slurmd; } || need+=(slurm-wlm)
have munged || need+=(munge)
if [ ${#need[@]} -eq 0 ]; then
  echo "ci_debian: every Debian package CI uses is installed"
  exit 0
fi
if [ "$(id -u)" != 0 ] || ! have apt-get; then
  echo "ci_debian: missing ${need[*]}, and this is not root with apt-get: the steps will say what they skip"
  exit 0
fi
echo "ci_debian: installing ${need[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get -o DPkg::Lock::Timeout=300 update -qq
apt-get -o DPkg::Lock::Timeout=300 install -y -qq --no-install-recommends "${need[@]}"
