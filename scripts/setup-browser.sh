#!/usr/bin/env bash
# Installs what the browser tests need, when missing: Debian's Chromium and ChromeDriver,
# and playwright-core (which drives that Chromium; it downloads no browser of its own).
set -euo pipefail
cd "$(dirname "$0")/.."

if [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; then
  echo "== installing Chromium"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null
fi
(cd tests/browser && npm ci --no-audit --no-fund --loglevel=error)
