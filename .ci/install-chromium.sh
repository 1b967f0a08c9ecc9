#!/usr/bin/env bash
# CI: Chromium (Debian package chromium) for the tests that load the published pages in a real
# browser (tests/browser.rs, through tests/common/cdp.rs). Installs only when /usr/bin/chromium
# is missing; CI runs as root.
set -euo pipefail
if [ -x /usr/bin/chromium ]; then
    exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends chromium >/dev/null
test -x /usr/bin/chromium
