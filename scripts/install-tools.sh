#!/usr/bin/env bash
# Installs what the web build and the browser tests need, skipping what is already there.
# Everything comes from crates.io, Debian's packages or npm: nothing is downloaded from elsewhere.
set -euo pipefail

need_web=1
need_browser=1
for a in "$@"; do
  case "$a" in
    --no-browser) need_browser=0 ;;
    --no-web) need_web=0 ;;
  esac
done

log() { printf '[install] %s\n' "$*" >&2; }

if [ "$need_web" = 1 ]; then
  if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
    log "adding the wasm32-unknown-unknown target"
    rustup target add wasm32-unknown-unknown
  fi
  # trunk 0.22 needs rustc >= 1.96; 0.21.14 is verified here.
  if [ "$(trunk --version 2>/dev/null || true)" != "trunk 0.21.14" ]; then
    log "installing trunk 0.21.14 (about 8 minutes on 2 cores)"
    cargo install --locked trunk@0.21.14
  fi
  # Must equal the wasm-bindgen crate version pinned in Cargo.toml and Trunk.toml.
  # Installed without --locked: its lockfile names a crate version this registry lacks.
  if [ "$(wasm-bindgen --version 2>/dev/null || true)" != "wasm-bindgen 0.2.130" ]; then
    log "installing wasm-bindgen-cli 0.2.130 (about 3 minutes)"
    cargo install wasm-bindgen-cli --version 0.2.130
  fi
fi

if [ "$need_browser" = 1 ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    log "installing Debian's nodejs and npm (for the browser test driver)"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq nodejs npm >/dev/null
  fi
  if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then
    log "installing Debian's chromium and chromium-driver"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium chromium-driver >/dev/null
  fi
  if [ -f tests/browser/package.json ] && [ ! -d tests/browser/node_modules/playwright-core ]; then
    log "installing playwright-core from npm (the system chromium is used; no browser download)"
    (cd tests/browser && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
  fi
fi
log "tools ready"
