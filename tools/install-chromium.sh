#!/usr/bin/env bash
# Installs Debian's Chromium for the browser tests (Playwright drives /usr/bin/chromium;
# no browser is downloaded by Playwright). Does nothing when it is already there.
# On a fresh CI machine: apt waits for a dpkg lock another apt holds (unattended upgrades at
# boot) instead of failing at once, retries its downloads, and a failed step is tried again
# (3 attempts); debconf never asks (DEBIAN_FRONTEND reaches apt through sudo too).
set -euo pipefail
if [ -x /usr/bin/chromium ]; then exit 0; fi
APT=(env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 -o Acquire::Retries=3)
[ "$(id -u)" -eq 0 ] || APT=(sudo "${APT[@]}")
retry() {
  local n
  for n in 1 2 3; do
    "$@" && return 0
    echo "install-chromium: '$*' failed (attempt $n of 3)" >&2
    [ "$n" -lt 3 ] && sleep $((20 * n))
  done
  return 1
}
retry "${APT[@]}" update -qq
retry "${APT[@]}" install -y -qq chromium >/dev/null
[ -x /usr/bin/chromium ] || { echo "install-chromium: no /usr/bin/chromium after the install" >&2; exit 1; }
