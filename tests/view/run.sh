#!/usr/bin/env bash
# tests/view/run.sh PAGE.html plan|campaign SCREENSHOT.png [DIR]: the browser check of `symdock view`
# (check.js). Set-up only when this test runs: Debian's chromium (apt, as root) and playwright-core
# from package-lock.json (npm ci, pinned) into tests/view/node_modules. Exit 77 (skipped) when they
# cannot be installed (not root, offline).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
# One set-up at a time: ctest -j runs both view tests at once, and a second `npm ci` deletes the
# node_modules the first one's check.js is loading from (seen in CI: "Cannot find module
# 'playwright-core'"); apt-get would meet dpkg's lock the same way.
exec 9>"${TMPDIR:-/tmp}/symdock-view-setup.lock"
flock 9
if [ ! -x /usr/bin/chromium ]; then
  if [ "$(id -u)" -ne 0 ] || ! { apt-get install -y --no-install-recommends chromium >/dev/null 2>&1 ||
                                   { apt-get update >/dev/null 2>&1 && apt-get install -y --no-install-recommends chromium >/dev/null 2>&1; }; }; then
    echo "view test: Debian's chromium is not installed and cannot be installed here" >&2
    exit 77
  fi
fi
if [ ! -f "$here/node_modules/playwright-core/package.json" ]; then
  command -v npm >/dev/null || { echo "view test: npm missing (nodejs, scripts/setup)" >&2; exit 77; }
  (cd "$here" && npm ci --no-audit --no-fund >/dev/null 2>&1) || { echo "view test: npm ci failed (offline?)" >&2; exit 77; }
fi
flock -u 9
exec node "$here/check.js" "$@"
