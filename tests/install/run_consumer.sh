#!/usr/bin/env bash
# Installs flexcrank from the build tree into a temporary prefix, builds the
# consumer project against it and runs it on the bundled model.
set -euo pipefail
build=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$src" -B "$tmp/b" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$tmp/b" >/dev/null
out=$("$tmp/b/my_app" "$tmp/prefix/share/flexcrank/models/fung_chen_1997.urdf")
echo "$out"
# v_3 amplitude at 100 rad/s, stable (README results table: 7.295e-4 m).
case "$out" in 0.00072952*" 1") ;; *) echo "unexpected output: $out" >&2; exit 1 ;; esac
# The crank torque at theta = 45 degrees (flexible_rod_in_your_system prints
# 2.900 there with gravity and a piston spring; without them it is the rod's
# inertia torque): a crash here would be the NDEBUG ABI mismatch.
torque=$("$tmp/b/my_simbody_app" "$tmp/prefix/share/flexcrank/models/fung_chen_1997.urdf")
echo "crank torque $torque N m"
awk -v t="$torque" 'BEGIN { exit !(t > 1 && t < 5) }' || { echo "unexpected torque: $torque" >&2; exit 1; }
# The midspan deflection 0.01 s from the rigid start (flexcrank corotational
# --t-end 0.01 prints 0 .. 5.5e-4 m over the run).
deflection=$("$tmp/b/my_corotational_app" "$tmp/prefix/share/flexcrank/models/fung_chen_1997.urdf")
echo "midspan deflection $deflection m"
awk -v d="$deflection" 'BEGIN { exit !(d > 1e-4 && d < 1e-3) }' || { echo "unexpected deflection: $deflection" >&2; exit 1; }
