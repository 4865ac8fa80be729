#!/bin/sh
# Builds the explainer's web page into $CARGO_TARGET_DIR/web (target/web by default):
# index.html, the wasm module and its JavaScript glue, all linked by relative paths, so the
# folder works from any path of any static host.
#
#   sh web/build.sh                       the page as published: wasm-opt -Oz
#   SHADELAB_WASM_OPT=0 sh web/build.sh   without wasm-opt (about a minute faster, larger)
#
# Needs (.ci/run installs them): the wasm32-unknown-unknown target (rustup), wasm-bindgen-cli
# at Cargo.lock's wasm-bindgen version (`cargo install wasm-bindgen-cli --version X`), and
# npm's binaryen for wasm-opt (`npm install` in web/; Debian's binaryen breaks the module).
set -eu

root=$(cd "$(dirname "$0")/.." && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
case $target in
    /*) ;;
    *) target=$PWD/$target ;;
esac
out=$target/web
cd "$root"

fail() {
    echo "web/build.sh: $*" >&2
    exit 1
}

wanted=$(sed -n '/^name = "wasm-bindgen"$/{n;s/^version = "\(.*\)"$/\1/p;}' Cargo.lock)
command -v wasm-bindgen >/dev/null ||
    fail "wasm-bindgen is not installed: cargo install wasm-bindgen-cli --version $wanted"
have=$(wasm-bindgen --version | cut -d' ' -f2)
[ "$have" = "$wanted" ] ||
    fail "wasm-bindgen is $have, Cargo.lock has $wanted: cargo install wasm-bindgen-cli --version $wanted"

# simd128 comes from .cargo/config.toml.
CARGO_TARGET_DIR=$target cargo build --locked --release --target wasm32-unknown-unknown \
    --features web --bin shadelab-web

rm -rf "$out"
mkdir -p "$out"
wasm-bindgen --target web --no-typescript --out-dir "$out" \
    "$target/wasm32-unknown-unknown/release/shadelab-web.wasm"

if [ "${SHADELAB_WASM_OPT:-1}" != 0 ]; then
    opt=$root/web/node_modules/.bin/wasm-opt
    [ -x "$opt" ] || fail "npm's binaryen is missing: (cd web && npm ci)"
    "$opt" -Oz "$out/shadelab-web_bg.wasm" -o "$out/shadelab-web_bg.opt.wasm"
    mv "$out/shadelab-web_bg.opt.wasm" "$out/shadelab-web_bg.wasm"
fi

cp web/index.html "$out/"
bytes=$(wc -c <"$out/shadelab-web_bg.wasm")
gzipped=$(gzip -9 -c "$out/shadelab-web_bg.wasm" | wc -c)
echo "web/build.sh: built $out (wasm $bytes bytes, $gzipped gzipped)"
