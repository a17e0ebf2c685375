#!/usr/bin/env bash
# Installs a software Vulkan driver when none is there (Debian's mesa-vulkan-drivers:
# lavapipe), for the tests that render with wgpu off-screen: the arm view's geometry
# tests and the UI snapshot. No GPU is needed.
set -euo pipefail

if ! ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1; then
  echo "== installing lavapipe (mesa-vulkan-drivers)"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers >/dev/null
fi
