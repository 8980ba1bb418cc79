#!/usr/bin/env bash
# Installs the Debian packages listed in deps/debian-packages.txt; with
# --optional also deps/debian-optional-packages.txt (checking tools: Blender).
# Idempotent: does nothing (and needs no network) when all are installed.
# Must run as root (or with sudo available) on Debian 12.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
lists=("$here/deps/debian-packages.txt")
case "${1:-}" in
  "") ;;
  --optional) lists+=("$here/deps/debian-optional-packages.txt") ;;
  *) echo "setup: unknown option '$1' (expected nothing or --optional)" >&2; exit 2 ;;
esac
mapfile -t pkgs < <(grep -hvE '^\s*(#|$)' "${lists[@]}")
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#pkgs[@]} packages already installed" >&2
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${#missing[@]} packages: ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
echo "setup: done" >&2
