#!/usr/bin/env bash
# One entry point for set-up, build, serve, test and benchmarks.
#   ./build.sh            set up, build the wasm package and data, serve www/ on 127.0.0.1
#   ./build.sh build      the same without serving
#   ./build.sh test       set up, then every check and test (what CI runs)
#   ./build.sh bench      set up, then print every benchmark
#   ./build.sh fuzz [S]   fuzz the BVH reader and the whole import pipeline, S seconds each (60)
# MOTION_DATA=DIR picks the motion data, the folder holding dataset-1/ (default
# $MOTION_DATA_ROOT/bandai-namco when MOTION_DATA_ROOT is set, else ../shared/data/bandai-namco,
# else a download into .data/bandai-namco). Tests find it the same way (tests/common/mod.rs): a
# test missing data it needs skips with one line saying what and where; with CI=true it fails.
# PORT=N picks the port (default 8080).
# FUZZ_SANITIZER=none fuzzes without AddressSanitizer (about three times the executions).
set -euo pipefail
cd "$(dirname "$0")"
ROOT=$PWD
WASM_BINDGEN_VERSION=0.2.130
export PATH="$HOME/.cargo/bin:$ROOT/node_modules/.bin:$PATH"

log() { printf '\033[1m== %s\033[0m\n' "$*" >&2; }

as_root() { if [ "$(id -u)" = 0 ]; then "$@"; else sudo "$@"; fi; }

setup() {
  rustup target list --installed | grep -q '^wasm32-unknown-unknown$' || { log "adding wasm32 target"; rustup target add wasm32-unknown-unknown; }
  rustup component list --installed | grep -q '^clippy' || rustup component add clippy
  rustup component list --installed | grep -q '^rustfmt' || rustup component add rustfmt
  if [ "$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')" != "$WASM_BINDGEN_VERSION" ]; then
    log "installing wasm-bindgen-cli $WASM_BINDGEN_VERSION"
    cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --locked --force \
      || cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --force
  fi
  command -v wasm-pack >/dev/null || { log "installing wasm-pack"; cargo install wasm-pack --locked || cargo install wasm-pack; }
  if [ ! -x node_modules/.bin/wasm-opt ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
    log "installing npm tools (binaryen, playwright-core, three)"
    npm ci --no-audit --no-fund
  fi
  if [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; then
    log "installing chromium and chromedriver from apt"
    as_root apt-get update -qq
    DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -qq chromium chromium-driver
  fi
}

# Prints the directory holding the motion data (a folder with dataset-1/ inside), downloading the
# page's default files from the data set's public repository when nothing local exists.
data_dir() {
  if [ -n "${MOTION_DATA:-}" ]; then echo "$MOTION_DATA"; return; fi
  if [ -n "${MOTION_DATA_ROOT:-}" ]; then echo "$MOTION_DATA_ROOT/bandai-namco"; return; fi
  if [ -d "$ROOT/../shared/data/bandai-namco/dataset-1" ]; then echo "$ROOT/../shared/data/bandai-namco"; return; fi
  local cache="$ROOT/.data/bandai-namco"
  mkdir -p "$cache/dataset-1"
  # A commit whose tree holds the BVH files one by one (later commits pack them in a Git LFS zip).
  local repo=https://raw.githubusercontent.com/BandaiNamcoResearchInc/Bandai-Namco-Research-Motiondataset
  local sub=dataset/Bandai-Namco-Research-Motiondataset-1
  local f ref got=0
  for content in walk walk-back walk-left walk-right run dash; do
    for style in normal happy sad angry proud not-confident masculinity feminine childish old tired active musical giant chimpira; do
      for take in 001 002; do
        [ "$take" = 002 ] && [ "$content" != walk ] && continue
        f="dataset-1_${content}_${style}_${take}.bvh"
        [ -s "$cache/dataset-1/$f" ] && continue
        [ "$got" = 0 ] && log "downloading Bandai Namco dataset-1 locomotion clips (CC BY-NC 4.0) into $cache" && got=1
        for ref in 3c23012e5022a736046171553a27a592735122c9 master; do
          curl -fsSL --retry 2 "$repo/$ref/$sub/data/$f" -o "$cache/dataset-1/$f.part" && mv "$cache/dataset-1/$f.part" "$cache/dataset-1/$f" && break
        done
        [ -s "$cache/dataset-1/$f" ] || { rm -f "$cache/dataset-1/$f.part"; log "could not download $f"; }
      done
    done
  done
  [ -s "$cache/LICENSE-CC-BY-NC-4.0.txt" ] || curl -fsSL "$repo/master/$sub/LICENSE" -o "$cache/LICENSE-CC-BY-NC-4.0.txt" || true
  echo "$cache"
}

build_wasm() {
  # The engine (www/pkg) for the page, and a viewer without the workspace, model and evaluation
  # (www/pkg-viewer: parsing, the canonical skeleton, a clip's cycle) for <motion-figure>.
  build_package www/pkg
  build_package www/pkg-viewer --no-default-features
}

build_package() {
  local out=$1
  shift
  # Extra arguments go to cargo.
  [ $# -eq 0 ] || set -- -- "$@"
  log "building wasm package into $out"
  # Profile `web` (Cargo.toml): opt-level 2, matrixmultiply at 3 (see there why not "s").
  wasm-pack build --target web --profile web --out-dir "$out" --no-typescript --no-pack "$@"
  local wasm=$out/motion_signatures_bg.wasm
  # wasm-opt from npm binaryen (Debian's binaryen writes broken modules); features Rust enables by
  # default, plus SIMD (.cargo/config.toml).
  wasm-opt -O3 --enable-simd --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext --enable-mutable-globals "$wasm" -o "$wasm.opt"
  mv "$wasm.opt" "$wasm"
  rm -f "$out/.gitignore"
  log "wasm ($out): $(wc -c <"$wasm") bytes raw, $(gzip -9c "$wasm" | wc -c) bytes gzipped"
}

build_data() {
  local dir; dir=$(data_dir)
  log "copying page data from $dir into www/data"
  cargo run --release --quiet --bin mosig -- manifest "$dir" --out www/data
}

case "${1:-serve}" in
  serve|build)
    setup
    build_wasm
    build_data
    if [ "${1:-serve}" = serve ]; then
      port=${PORT:-8080}
      log "serving www/ at http://127.0.0.1:$port/"
      exec python3 -m http.server "$port" --bind 127.0.0.1 --directory www
    fi
    ;;
  test)
    setup
    log "cargo fmt --check"; cargo fmt --all -- --check
    log "cargo clippy (host)"; cargo clippy --all-targets -- -D warnings
    log "cargo clippy (wasm32)"; cargo clippy --target wasm32-unknown-unknown --lib --test wasm -- -D warnings
    log "cargo clippy (wasm32 viewer)"; cargo clippy --target wasm32-unknown-unknown --lib --no-default-features -- -D warnings
    rustup target list --installed | grep -q '^wasm32-wasip1$' || rustup target add wasm32-wasip1
    log "cargo clippy (wasm32 unit tests)"; cargo clippy --target wasm32-wasip1 --lib --profile test -- -D warnings
    log "cargo doc (no broken or private links)"; RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --lib --quiet
    # The tests read the same data as the page (downloaded here on a clean clone).
    MOTION_DATA=$(data_dir)
    export MOTION_DATA
    # tests/motion.rs writes the BVH exports that three.js must accept below; none may be stale.
    rm -rf target/tmp/bvh-export
    log "cargo test"; cargo test
    log "three.js BVHLoader accepts the BVH exports of cargo test"; node tests/node/bvhloader_accepts.mjs
    # The library's unit tests again in WebAssembly with SIMD (the kernels of src/tensor/simd.rs
    # exist only there), run by Node's WASI.
    log "cargo test --lib in WebAssembly (wasm32-wasip1 + simd128 in Node)"
    CARGO_TARGET_WASM32_WASIP1_RUNNER="node --no-warnings bench/wasi.mjs" cargo test --target wasm32-wasip1 --lib -- --nocapture
    log "wasm-pack test (headless chromium)"
    CHROMEDRIVER=/usr/bin/chromedriver WASM_BINDGEN_TEST_TIMEOUT=120 wasm-pack test --headless --chrome --release -- --test wasm
    build_wasm
    build_data
    log "page tests (playwright-core + chromium)"; node tests/web/run.mjs
    ;;
  bench)
    setup
    failed=0
    data=$(cd "$(data_dir)" && pwd)
    log "native benchmarks"
    cargo run --release --quiet --bin mosig -- bench all "$data" || { log "native benchmarks failed"; failed=1; }
    log "the same benchmarks in WebAssembly (wasm32-wasip1 in Node's V8)"
    rustup target list --installed | grep -q '^wasm32-wasip1$' || rustup target add wasm32-wasip1
    cargo build --release --quiet --target wasm32-wasip1 --bin mosig
    for topic in parse cycles "tensor --quick" eval; do
      # shellcheck disable=SC2086
      node --no-warnings bench/wasi.mjs target/wasm32-wasip1/release/mosig.wasm bench $topic "$data" || { log "wasm benchmark $topic failed"; failed=1; }
    done
    # The 100×20×6000 runs (~0.6 GB live) often crash Node 20 (SIGSEGV) mid-run under its signal-based
    # bounds checks; explicit bounds checks get them through, but Node may still crash at the very end,
    # after every figure is printed, so that crash alone does not fail the benchmarks.
    node --no-warnings --wasm-enforce-bounds-checks bench/wasi.mjs target/wasm32-wasip1/release/mosig.wasm bench tensor --large \
      || log "wasm benchmark tensor --large: Node ended abnormally (check that its four lines printed)"
    log "three.js BVHLoader on the same files"
    node bench/parse_three.mjs "$data/dataset-1" || failed=1
    build_wasm
    build_data
    log "the page's wasm package (www/pkg) in Node"
    node tests/web/bench.mjs "$data" || { log "www/pkg benchmarks failed"; failed=1; }
    log "page benchmarks (headless chromium)"
    node tests/web/bench-page.mjs || { log "page benchmarks failed"; failed=1; }
    exit "$failed"
    ;;
  fuzz)
    seconds=${2:-60}
    rustup toolchain list | grep -q '^nightly' || { log "installing the nightly toolchain"; rustup toolchain install nightly --profile minimal; }
    command -v cargo-fuzz >/dev/null || { log "installing cargo-fuzz"; cargo install cargo-fuzz --locked || cargo install cargo-fuzz; }
    log "writing seeds (tests/fixtures/ and generated walks) into fuzz/corpus/"
    cargo run --quiet --manifest-path fuzz/Cargo.toml --bin seeds
    for target in parse pipeline; do
      log "fuzzing $target for ${seconds}s (findings go to fuzz/artifacts/$target/)"
      cargo +nightly fuzz run -s "${FUZZ_SANITIZER:-address}" "$target" "fuzz/corpus/$target" -- -dict=fuzz/bvh.dict \
        -max_total_time="$seconds" -max_len=131072 -timeout=20 -rss_limit_mb=2048 -print_final_stats=1
    done
    ;;
  *) echo "usage: ./build.sh [serve|build|test|bench|fuzz [SECONDS]]" >&2; exit 2 ;;
esac
