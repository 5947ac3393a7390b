#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Regenerates the bundled logs of datasets/logs/ bit for bit with frfkit's own chirp runner, each
# from the plant file beside it in datasets/plants/, and their checksum list SHA256SUMS
# (datasets/README.md says what each log is for; docs/FORMATS.md §1 and §5 the format and flags).
#
#   scripts/make_datasets.sh [FRFKIT [OUTDIR [LOG...]]]
#   scripts/make_datasets.sh --list
#
# FRFKIT is the frfkit binary (default: $FRFKIT, else build/apps/frfkit); the script builds
# nothing. OUTDIR (default: this repository's datasets/) receives logs/LOG.csv and SHA256SUMS.
# Given LOG names (as in logs/, without .csv), only those logs are written and SHA256SUMS is
# left alone. --list prints every log's name, one a line.
# shellcheck disable=SC2086  # the flag lists ($acc, $drive, args[]) are split on blanks on purpose
set -euo pipefail
set -f  # ... and never globbed

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
plants=$repo/datasets/plants

# Every log: its name, its plant and the arguments of `frfkit simulate` after --plant. Unless an
# entry says otherwise: the default experiment, a 60 s linear chirp 0.1-20 Hz at 1 kHz, 0.5 N·m,
# faded in and out over 1 s, zero-order hold. Digits: 7 in the reference log of Fig 2.10, 5 under
# 40 dB of output noise and 4 under 20 dB (the rounding then sits at least 40 dB below the noise,
# and identify's parameters move by under 1 % of their std); columns: those identify reads.
names=()
declare -A plant args
entry() {
  local name=$1
  names+=("$name")
  plant[$name]=$2
  shift 2
  args[$name]="$*"
}
acc="--columns t,tau_m,acc_m"
# The thesis sets and the beam_fem presets, 40 dB of output noise, first-order hold (the
# sampled-data FRF then equals G(jω), docs/MATH.md §6). Fig 2.10 keeps every channel.
entry thesis_fig_2_10_chirp_foh_40db thesis_fig_2_10 --hold foh --noise-snr-db 40 --seed 7 --digits 7
entry thesis_fig_2_7_chirp_foh_40db thesis_fig_2_7 --hold foh --noise-snr-db 40 --seed 10 $acc --digits 5
entry thesis_appendix_b_kg32_chirp_foh_40db thesis_appendix_b_kg32 --hold foh --noise-snr-db 40 --seed 20 $acc --digits 5
entry thesis_appendix_c_kg32_chirp_foh_40db thesis_appendix_c_kg32 --hold foh --noise-snr-db 40 --seed 30 $acc --digits 5
entry thesis_appendix_d_n5_chirp_foh_40db thesis_appendix_d_n5 --hold foh --noise-snr-db 40 --seed 40 $acc --digits 5
entry thesis_appendix_d_n15_chirp_foh_40db thesis_appendix_d_n15 --hold foh --noise-snr-db 40 --seed 50 $acc --digits 5
entry beam_fem_one_resonance_chirp_foh_40db beam_fem_one_resonance --hold foh --noise-snr-db 40 --seed 60 $acc --digits 5
entry beam_fem_two_resonances_chirp_foh_40db beam_fem_two_resonances --hold foh --noise-snr-db 40 --seed 70 $acc --digits 5
# Zero-order hold, as a drive holds its torque.
entry thesis_fig_2_7_chirp_zoh_40db thesis_fig_2_7 --noise-snr-db 40 --seed 80 $acc --digits 5
entry thesis_fig_2_10_chirp_zoh_40db thesis_fig_2_10 --noise-snr-db 40 --seed 90 $acc --digits 5
# 20 dB of output noise.
entry thesis_fig_2_7_chirp_foh_20db thesis_fig_2_7 --hold foh --noise-snr-db 20 --seed 100 $acc --digits 4
entry thesis_fig_2_10_chirp_foh_20db thesis_fig_2_10 --hold foh --noise-snr-db 20 --seed 110 $acc --digits 4
# Closed loop: the weak PD servo with the chirp as its position reference (0.02 rad), logged as ref.
entry thesis_fig_2_10_closed_loop_zoh_40db thesis_fig_2_10 --closed-loop --inject reference --amplitude 0.02 --noise-snr-db 40 --seed 120 --columns t,tau_m,acc_m,pos_m,ref --digits 5
# Position only: the motor angle of a 16-bit encoder (65536 counts a turn, no other noise), in rad
# with 8 digits, which keep it within 1/100 of a count.
entry thesis_fig_2_10_chirp_foh_position_only thesis_fig_2_10 --hold foh --encoder-counts 65536 --columns t,tau_m,pos_m --digits 8
# A drive's logger: no metadata, its own column names, the current in A (torque constant
# 0.5 N·m/A, 40 dB of current noise) and the angle in whole counts of a 4096-count encoder
# (2π/4096 rad a count).
drive="--encoder-counts 4096 --input-noise-snr-db 40 --no-metadata --columns t,tau_m,pos_m --rename t=time,tau_m=iq,pos_m=enc --scale tau_m=0.5,pos_m=1.5339807878856412e-03 --digits 5"
entry thesis_fig_2_7_chirp_zoh_drive_logger thesis_fig_2_7 --seed 140 $drive
entry thesis_fig_2_10_chirp_zoh_drive_logger thesis_fig_2_10 --seed 150 $drive

if [ "${1:-}" = "--list" ]; then
  printf '%s\n' "${names[@]}"
  exit 0
fi
frfkit=${1:-${FRFKIT:-$repo/build/apps/frfkit}}
out=${2:-$repo/datasets}
wanted=("${@:3}")
for name in "${wanted[@]}"; do
  [ -n "${plant[$name]+set}" ] || { echo "make_datasets.sh: no log '$name' (see --list)" >&2; exit 2; }
done
[ "${#wanted[@]}" -gt 0 ] || wanted=("${names[@]}")
[ -x "$frfkit" ] || { echo "make_datasets.sh: FRFKIT: '$frfkit' is not an executable (build it first)" >&2; exit 2; }

mkdir -p "$out/logs"
for name in "${wanted[@]}"; do
  if ! err=$("$frfkit" simulate --plant "$plants/${plant[$name]}.json" ${args[$name]} \
    -o "$out/logs/$name.csv" 2>&1 >/dev/null); then
    echo "make_datasets.sh: $name: $err" >&2
    exit 2
  fi
done
if [ "$#" -le 2 ]; then
  (cd "$out" && printf 'logs/%s.csv\n' "${names[@]}" | LC_ALL=C sort | xargs sha256sum >SHA256SUMS)
fi
