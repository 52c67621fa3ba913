#!/usr/bin/env bash
# Builds meshwalk-wasm for the browser: cargo (wasm32-unknown-unknown, release), then
# wasm-bindgen --target web into web/src/engine/pkg (ignored by git), which the viewer
# imports. wasm-bindgen-cli must be the exact version of the wasm-bindgen crate in
# Cargo.lock (the generated glue and the crate's ABI change together): installed with
# `cargo install --locked` when missing or different.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
CARGO="${CARGO:-cargo}"
out="web/src/engine/pkg"
target_dir="$("$CARGO" metadata --format-version 1 --no-deps | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
target_dir="${target_dir:-$root/target}"

if command -v rustup >/dev/null && ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
    rustup target add wasm32-unknown-unknown
fi

version="$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)"
if [ -z "$version" ]; then
    echo "build-wasm: no wasm-bindgen in Cargo.lock" >&2
    exit 1
fi
if ! command -v wasm-bindgen >/dev/null || [ "$(wasm-bindgen --version | awk '{print $2}')" != "$version" ]; then
    echo "build-wasm: installing wasm-bindgen-cli $version"
    # --locked builds the CLI's own tested dependency versions; a registry mirror that
    # lags behind the CLI's lock file refuses that, and then the newest compatible
    # versions are the next best thing.
    "$CARGO" install wasm-bindgen-cli --version "$version" --locked ||
        "$CARGO" install wasm-bindgen-cli --version "$version"
fi

"$CARGO" build --locked --release --target wasm32-unknown-unknown -p meshwalk-wasm
rm -rf "$out"
wasm-bindgen --target web --out-dir "$out" --out-name meshwalk_wasm \
    "$target_dir/wasm32-unknown-unknown/release/meshwalk_wasm.wasm"
echo "build-wasm: $(du -k "$out/meshwalk_wasm_bg.wasm" | cut -f1) KiB wasm in $out"
