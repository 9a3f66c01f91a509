#!/usr/bin/env bash
# The C API from C and C++: builds libfuzzytrack_c (static and shared), writes the Rust
# library's reference values (crates/fuzzytrack-capi/examples/capi_expected.rs), compiles the C
# program and the ros2_control-shaped C++ class with -Wall -Wextra -Werror against the
# committed header, links them (C: statically and dynamically; C++: statically) and checks
# that they reproduce the reference values to 1e-12.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
target=$(cargo metadata --format-version 1 --no-deps \
    | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
cargo build --release -q -p fuzzytrack-capi
lib="$target/release"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo run --release -q -p fuzzytrack-capi --example capi_expected > "$work/expected.txt"
echo "reference cases: $(wc -l < "$work/expected.txt")"

inc="crates/fuzzytrack-capi/include"
ex="crates/fuzzytrack-capi/examples"
# Libraries the Rust standard library needs when linked statically.
syslibs="-lpthread -ldl -lm"
gcc -std=c99 -Wall -Wextra -Werror -pedantic -I"$inc" "$ex/c/check_capi.c" \
    "$lib/libfuzzytrack_c.a" $syslibs -o "$work/check_capi_static"
gcc -std=c99 -Wall -Wextra -Werror -pedantic -I"$inc" "$ex/c/check_capi.c" \
    -L"$lib" -lfuzzytrack_c -Wl,-rpath,"$lib" -lm -o "$work/check_capi_shared"
g++ -std=c++17 -Wall -Wextra -Werror -pedantic -I"$inc" "$ex/cpp/ros2_style_controller.cpp" \
    "$lib/libfuzzytrack_c.a" $syslibs -o "$work/ros2_style_controller"
# The header also compiles as C++ on its own (extern "C", no C-only constructs).
echo '#include "fuzzytrack.h"' | g++ -std=c++11 -Wall -Wextra -Werror -I"$inc" -x c++ -fsyntax-only -

"$work/check_capi_static" "$work/expected.txt" "$root"
"$work/check_capi_shared" "$work/expected.txt" "$root"
"$work/ros2_style_controller" "$work/expected.txt"
