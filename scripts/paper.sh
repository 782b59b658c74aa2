#!/usr/bin/env bash
# Reproduces the seed paper's results (docs/paper.md) into out/paper/; with --figures it also
# copies the figures to docs/figures/ (what docs/paper.md shows). Each HALE run is 40 s of
# simulated flight with a free wake (a few minutes on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
WHATS="table2 fig8 fig10 fig11 fig12 fig13 fig14 fig14b fig15 fig16 fig17 all"
usage() {
  cat <<EOT
usage: scripts/paper.sh [--figures] [WHAT]   (default: all)
  WHAT is one of:
    table2  HALE trim, rigid and flexible (Table 2)
    fig8    elastic Goland wing in a gust, tip response
    fig10   HALE impulsive start at several angles of attack (FIG10_ALPHAS)
    fig11   HALE gust from trim, gust lengths (FIG11_LENGTHS, chords)
    fig12   HALE gust from trim, gust speeds (FIG12_SPEEDS_FT_S)
    fig13   HALE gust snapshots and wake
    fig14   AR 6 wing with stall, spanwise lift at 5, 20 and 30 deg
    fig14b  AR 6 wing in time, stall correcting the loads or the circulation
    fig15   AR 6 lift curve with and without stall
    fig16   HALE with and without stall (FIG16_ALPHAS)
    fig17   HALE gust with and without stall
    all     every one of the above
  Results go to out/paper/; --figures also copies the plots into docs/figures/.
EOT
}
figures=false
what=all
for arg in "$@"; do
  case "$arg" in
    --figures) figures=true ;;
    -h|--help) usage; exit 0 ;;
    *) what=$arg ;;
  esac
done
case " $WHATS " in
  *" $what "*) ;;
  *) usage >&2; exit 2 ;;
esac
cargo build --release -q -p nansi-cli
N=${CARGO_TARGET_DIR:-target}/release/nansi
OUT=out/paper
mkdir -p "$OUT"

# figure SRC NAME: the plot SRC as docs/figures/NAME, with --figures only.
figure() {
  if $figures; then
    mkdir -p docs/figures
    cp "$1" "docs/figures/$2"
  fi
}

# The paper's lattice: uniform strips on the beam elements (the shipped cases grade the outer
# ones toward the tip; see docs/paper.md, Table 2).
UNIFORM='spacing "uniform"'
# and its 100-row wake for the HALE runs (docs/paper.md).
WAKE100='max_rows 100'

# case_with FILE KEY VALUE...: a copy of FILE with each "KEY = ..." line set to VALUE.
case_with() {
  local src=$1; shift
  local text; text=$(cat "$src")
  while [ $# -gt 1 ]; do
    text=$(printf '%s\n' "$text" | sed -E "s|^($1) = [^#]*|\1 = $2   |")
    shift 2
  done
  printf '%s\n' "$text"
}

if [ "$what" = table2 ] || [ "$what" = all ]; then
  case_with cases/hale.toml $UNIFORM $WAKE100 > "$OUT/hale_table2.toml"
  $N trim "$OUT/hale_table2.toml" --json --out "$OUT/table2" --overwrite | tee "$OUT/table2.json"
fi
if [ "$what" = fig8 ] || [ "$what" = all ]; then
  # The paper's lattice and step: 8 chordwise panels, U dt = c/8, free wake.
  case_with cases/goland-gust.toml $UNIFORM chordwise_panels 8 dt_chords 0.125 steps 240 \
    model '"free"' max_rows 240 > "$OUT/goland_gust_fig8.toml"
  $N run "$OUT/goland_gust_fig8.toml" --out "$OUT/fig8" --overwrite --json > "$OUT/fig8.json"
  figure "$OUT/fig8/plots/tip.png" "fig08_goland_gust_tip.png"
fi
if [ "$what" = fig10 ] || [ "$what" = all ]; then
  for a in ${FIG10_ALPHAS:-4 6.5 8 10 12 14 16}; do
    # Wind frame (gravity along -z of the wing), as in docs/paper.md.
    case_with cases/hale.toml $UNIFORM $WAKE100 alpha_deg "$a" level_flight false > "$OUT/hale_aoa_$a.toml"
    $N run "$OUT/hale_aoa_$a.toml" --out "$OUT/fig10_aoa_$a" --overwrite --json > "$OUT/fig10_aoa_$a.json" || true
    figure "$OUT/fig10_aoa_$a/plots/tip.png" "fig10_hale_aoa_${a}.png"
  done
fi
if [ "$what" = fig11 ] || [ "$what" = all ]; then
  for lg in ${FIG11_LENGTHS:-15 20 25 30}; do
    case_with cases/hale-gust.toml $UNIFORM length_chords "$lg" > "$OUT/hale_gust_lg_$lg.toml"
    $N run "$OUT/hale_gust_lg_$lg.toml" --out "$OUT/fig11_lg_$lg" --overwrite --json > "$OUT/fig11_lg_$lg.json" || true
    figure "$OUT/fig11_lg_$lg/plots/tip.png" "fig11_hale_gust_lg_${lg}.png"
  done
fi
if [ "$what" = fig12 ] || [ "$what" = all ]; then
  for vg in ${FIG12_SPEEDS_FT_S:-10 15 20 25}; do
    ms=$(awk "BEGIN { print $vg * 0.3048 }")
    case_with cases/hale-gust.toml $UNIFORM amplitude_m_s "$ms" > "$OUT/hale_gust_vg_$vg.toml"
    $N run "$OUT/hale_gust_vg_$vg.toml" --out "$OUT/fig12_vg_$vg" --overwrite --json > "$OUT/fig12_vg_$vg.json" || true
    figure "$OUT/fig12_vg_$vg/plots/tip.png" "fig12_hale_gust_vg_${vg}ftps.png"
  done
fi
if [ "$what" = fig14 ] || [ "$what" = all ]; then
  for a in 5 20 30; do
    case_with cases/rect-ar6-naca0012.toml alpha_deg "$a" > "$OUT/ar6_aoa_$a.toml"
    $N static "$OUT/ar6_aoa_$a.toml" --out "$OUT/fig14_aoa_$a" --overwrite --json > "$OUT/fig14_aoa_$a.json"
    figure "$OUT/fig14_aoa_$a/plots/spanwise.png" "fig14_ar6_spanwise_aoa_${a}.png"
  done
fi
if [ "$what" = fig15 ] || [ "$what" = all ]; then
  $N sweep cases/rect-ar6-naca0012.toml --alpha-deg 0:30:1 --out "$OUT/fig15" --overwrite --json > "$OUT/fig15.json"
  figure "$OUT/fig15/plots/lift_curve.png" "fig15_ar6_lift_curve.png"
fi
if [ "$what" = fig16 ] || [ "$what" = all ]; then
  for a in ${FIG16_ALPHAS:-6.5 16}; do
    case_with cases/hale-stall.toml $UNIFORM $WAKE100 alpha_deg "$a" level_flight false > "$OUT/hale_stall_aoa_$a.toml"
    $N run "$OUT/hale_stall_aoa_$a.toml" --out "$OUT/fig16_stall_aoa_$a" --overwrite --json > "$OUT/fig16_stall_aoa_$a.json" || true
    figure "$OUT/fig16_stall_aoa_$a/plots/tip.png" "fig16_hale_stall_aoa_${a}.png"
    case_with cases/hale.toml $UNIFORM $WAKE100 alpha_deg "$a" level_flight false > "$OUT/hale_nostall_aoa_$a.toml"
    [ -f "$OUT/fig10_aoa_$a/summary.json" ] || $N run "$OUT/hale_nostall_aoa_$a.toml" --out "$OUT/fig10_aoa_$a" --overwrite --json > "$OUT/fig10_aoa_$a.json" || true
  done
fi
if [ "$what" = fig17 ] || [ "$what" = all ]; then
  # V_G = 20 ft/s, L_G = 30 chords from trim, with and without stall.
  case_with cases/hale-gust.toml $UNIFORM length_chords 30 > "$OUT/hale_gust_lg_30.toml"
  sed 's|^\[wake\]|[stall]\npolar = "naca0012-sheldahl"\nsymmetric = true\n\n[wake]|' "$OUT/hale_gust_lg_30.toml" > "$OUT/hale_gust_stall_lg_30.toml"
  $N run "$OUT/hale_gust_stall_lg_30.toml" --out "$OUT/fig17_stall" --overwrite --json > "$OUT/fig17_stall.json" || true
  figure "$OUT/fig17_stall/plots/tip.png" "fig17_hale_gust_stall.png"
  [ -f "$OUT/fig11_lg_30/summary.json" ] || $N run "$OUT/hale_gust_lg_30.toml" --out "$OUT/fig11_lg_30" --overwrite --json > "$OUT/fig11_lg_30.json" || true
  figure "$OUT/fig11_lg_30/plots/tip.png" "fig11_hale_gust_lg_30.png"
fi
if [ "$what" = fig14b ] || [ "$what" = all ]; then
  # The two stall modes in time: loads only (the paper's) and circulation (the wake carries it).
  for mode in loads circulation; do
    case_with cases/rect-ar6-naca0012.toml mode "\"$mode\"" > "$OUT/ar6_mode_$mode.toml"
    $N run "$OUT/ar6_mode_$mode.toml" --out "$OUT/fig14b_$mode" --overwrite --json > "$OUT/fig14b_$mode.json"
  done
fi
if [ "$what" = fig13 ] || [ "$what" = all ]; then
  case_with cases/hale-gust.toml $UNIFORM length_chords 30 > "$OUT/hale_gust_lg_30.toml"
  $N run "$OUT/hale_gust_lg_30.toml" --out "$OUT/fig13" --overwrite --json > "$OUT/fig13.json" || true
  figure "$OUT/fig13/plots/snapshots.png" "fig13_hale_gust_snapshots.png"
  figure "$OUT/fig13/plots/wake_side.png" "fig13_hale_gust_wake_side.png"
fi
