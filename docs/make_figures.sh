#!/usr/bin/env bash
# Regenerates the README's charts (seed's Figures 4-6, lightly damped model).
set -euo pipefail
cd "$(dirname "$0")/.."
tool=./build/bin/flexcrank
model=models/fung_chen_1997_light.urdf
tmp=$(mktemp -d)
$tool sweep $model --omega-min 10 --omega-max 10000 --points 200 --lambda 0.2,0.35,0.5 --bc slider --out "$tmp/fig4" >/dev/null
$tool sweep $model --omega-min 10 --omega-max 10000 --points 200 --lambda 0.05,0.2 --bc slider,pinned --out "$tmp/fig56" >/dev/null
cp "$tmp/fig4/sweep_slider.svg" docs/figures/fig4_lambda.svg
cp "$tmp/fig56/sweep_lambda_0.05.svg" docs/figures/fig5_slider_vs_pinned_lambda_0.05.svg
cp "$tmp/fig56/sweep_lambda_0.2.svg" docs/figures/fig6_slider_vs_pinned_lambda_0.2.svg
$tool stability models/fung_chen_1997.urdf --omega-min 100 --omega-max 20000 --points 60 --lambda 0.05,0.1,0.2,0.35,0.5 --out "$tmp/stab" >/dev/null
cp "$tmp/stab/stability.svg" docs/figures/stability_map.svg
rm -rf "$tmp"
# The deformed rod over one period (Simbody, animated SVG; static viewers show theta = 0).
$tool simulate models/fung_chen_1997.urdf --lambda 0.3 --omega 300 --animate docs/figures/rod_animation.svg >/dev/null
# Work-precision chart (CPU against steady-state error, every method).
wp=$(mktemp -d)
$tool workprecision models/fung_chen_1997.urdf --out "$wp" >/dev/null
cp "$wp/workprecision.svg" docs/figures/workprecision.svg
# The same on 16 elements, where modal reduction pays (4.5 min: the full model's shooting runs into its cap,
# the explicit runs on the quasi-static model take ~15 s each; the 4-element one 1.5 min).
$tool workprecision models/fung_chen_1997.urdf --elements 16 --out "$wp" >/dev/null
cp "$wp/workprecision.svg" docs/figures/workprecision_n16.svg
$tool linearization models/fung_chen_1997.urdf --out "$wp" >/dev/null
cp "$wp/linearization.svg" docs/figures/linearization.svg
rm -rf "$wp"
# The flexible pendulum (corotational beam example).
./build/bin/flexible_pendulum docs/figures/flexible_pendulum.svg >/dev/null
# The compressor on the corotational beam (motor, flywheel, gas force, friction, gravity).
./build/bin/flexcrank corotational models/fung_chen_1997_compressor.urdf --chart docs/figures/compressor.svg >/dev/null
# Accuracy per node of the corotational beam's two elements (25 min on 2 cores; the CSV keeps the numbers,
# `bench_corotational_convergence docs/figures --chart-only` redraws the chart from it).
./build/bin/bench_corotational_convergence docs/figures >/dev/null
# Work against precision of the corotational integrators (3.5 min on 2 cores; `--chart-only` redraws from the CSV).
./build/bin/bench_corotational_workprecision docs/figures >/dev/null
