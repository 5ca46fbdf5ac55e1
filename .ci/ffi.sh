#!/usr/bin/env bash
# The C ABI (quadctl-ffi, docs/c-abi.md) beyond `cargo test --workspace`, which already runs its
# C test at the default settings: the float API and a larger pool on the host, six and eight
# rotors, and the staticlib for the Cortex-M4F/M7 target at both precisions and for six rotors.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never

# Single precision and three controllers: the C program against the Rust API, bit for bit.
QUADCTL_PRECISION=f32 QUADCTL_POOL_SIZE=3 cargo test -p quadctl-ffi
# Six rotors (w_cmd[6]): the C programs against the Rust API, bit for bit; the test checks the
# build is of six rotors (QUADCTL_EXPECT_ROTORS) and that rotors past the fourth saturate.
hexarotor=specs/hexarotor.toml
QUADCTL_SPEC=$hexarotor QUADCTL_EXPECT_ROTORS=6 cargo test -p quadctl-ffi
# Eight: the same vehicle on "octo-x" (no spec of the repository has eight rotors).
mkdir -p target
sed 's/^layout = "hex-x"/layout = "octo-x"/' "$hexarotor" >target/ffi-octorotor.toml
QUADCTL_SPEC=target/ffi-octorotor.toml QUADCTL_EXPECT_ROTORS=8 cargo test -p quadctl-ffi

if ! command -v rustup >/dev/null 2>&1; then
  echo "error: rustup is missing: cannot add the target thumbv7em-none-eabihf" >&2
  exit 1
fi
rustup target add thumbv7em-none-eabihf
lib=target/thumbv7em-none-eabihf/release/libquadctl_ffi.a
functions=(quadctl_abi_version quadctl_spec_id quadctl_sample_time quadctl_preview_len
  quadctl_pool_size quadctl_rotors quadctl_open quadctl_close quadctl_step quadctl_step_yaw quadctl_safe_command
  quadctl_reset quadctl_set_observer quadctl_status_str)
host=$(rustc -vV | sed -n 's/^host: //p')
lld="$(rustc --print sysroot)/lib/rustlib/$host/bin/rust-lld"

# Link every function of the archive into an image, as a C firmware would (--gc-sections), and
# look at what it holds: no panic path may survive; `$1` = f32: no f64 soft-float routine either.
# `$2`, when given, is the rotor count the build's header (QUADCTL_HEADER_OUT=$header_dir) must
# state.
header_dir=target/ffi-include
check_image() {
  if [ -n "${2:-}" ]; then
    grep -q "^#define QUADCTL_ROTORS $2\$" "$header_dir/quadctl.h" ||
      { echo "error: the library's header is not of $2 rotors" >&2; exit 1; }
  fi
  local undefined=() f
  for f in "${functions[@]}"; do undefined+=(-u "$f"); done
  "$lld" -flavor gnu --gc-sections -e quadctl_step "${undefined[@]}" "$lib" -o target/ffi-image.elf
  local symbols
  symbols=$(nm target/ffi-image.elf)
  for f in "${functions[@]}"; do
    grep -q " T $f\$" <<<"$symbols" || { echo "error: $f is not in the image" >&2; exit 1; }
  done
  if grep -qi 'panic' <<<"$symbols"; then
    echo "error: a panic path survives in the $1 image:" >&2
    grep -i 'panic' <<<"$symbols" >&2
    exit 1
  fi
  if [ "$1" = f32 ] && grep -qE '__(aeabi_d|adddf3|subdf3|muldf3|divdf3)' <<<"$symbols"; then
    echo "error: the f32 image links f64 soft-float routines" >&2
    exit 1
  fi
  size target/ffi-image.elf
}

# The paper spec as it is (f64), then in f32 with the FPU's square root, as for an M4F.
cargo build -p quadctl-ffi --release --target thumbv7em-none-eabihf
check_image f64
QUADCTL_PRECISION=f32 cargo build -p quadctl-ffi --release --target thumbv7em-none-eabihf \
  --features fpu-sqrt-f32
check_image f32
# Six rotors, f64 and f32.
QUADCTL_SPEC=$hexarotor QUADCTL_HEADER_OUT=$header_dir \
  cargo build -p quadctl-ffi --release --target thumbv7em-none-eabihf
check_image f64 6
QUADCTL_SPEC=$hexarotor QUADCTL_PRECISION=f32 QUADCTL_HEADER_OUT=$header_dir \
  cargo build -p quadctl-ffi --release --target thumbv7em-none-eabihf --features fpu-sqrt-f32
check_image f32 6
