#!/bin/sh
# Write the seeds of the trace and shard harnesses (tests/fuzz/seeds/ev5,
# mme, shard) from the real test data in tests/data (copies of the shared
# data, tests/data/README-measured.md) and from shards the program writes:
#   sh tests/fuzz/make_seeds.sh [BIN]      (BIN: build/crashpulse)
# Each seed is a bundle of files (tests/fuzz/fuzz_files.h) below 64 KiB,
# the longest input make fuzz gives a harness: excerpts of the records,
# with the sample counts their headers give made to match.
set -eu
cd "$(dirname "$0")/../.."
bin=${1:-build/crashpulse}
ev5=tests/data/nhtsa-10146
mme=tests/data/iso-mme-example
out=tests/fuzz/seeds
mkdir -p "$out/ev5" "$out/mme" "$out/shard"

# EV5: the description with only some channels listed, sample numbers
# NFP..NLP (fields 15 and 16), and those lines of each channel file (line k
# holds sample -500 + k - 1).
ev5_seed() { # NAME NFP NLP CHANNEL...
  name=$1 nfp=$2 nlp=$3; shift 3
  {
    echo "=== v10146.EV5"
    awk -F'|' -v OFS='|' -v nfp="$nfp" -v nlp="$nlp" -v keep=" $* " '
      /^----- INSTRUMENTATION -----/ { print; instr = 1; next }
      instr && /^-----/ { instr = 0 }
      instr { if (index(keep, " " $2 " ")) { $15 = nfp; $16 = nlp; print }; next }
      { print }' "$ev5/v10146.EV5"
    for c in "$@"; do
      f=$(printf '%03d' "$c")
      echo "=== v10146.$f"
      sed -n "$((nfp + 501)),$((nlp + 501))p" "$ev5/v10146.$f"
    done
  } > "$out/ev5/$name"
}
ev5_seed v10146-93-94 -50 949 93 94
ev5_seed v10146-99-short -20 179 99

# ISO-MME: the channel list, and channel 1 cut to its first 600 samples
# (header lines up to "Number of samples", the count made 600).
mme_001() { # UNIT DIMENSION
  awk -v unit="$1" -v dim="$2" '
    /^Number of samples/ { print "Number of samples           :600"; next }
    /^Unit / && unit != "" { print "Unit                        :" unit; next }
    /^Dimension / && dim != "" { print "Dimension                   :" dim; next }
    { print }' "$mme/test.001" | head -n 633
}
{ echo "=== test.chn"; cat "$mme/test.chn"; echo "=== test.001"; mme_001 "" ""; } > "$out/mme/chn-001-moment"
{ echo "=== test.chn"; cat "$mme/test.chn"; echo "=== test.001"; mme_001 g AC; } > "$out/mme/chn-001-accel-g"
{
  echo "=== test.mme"
  printf 'Data format edition number  :1.6\nLaboratory name             :NOVALUE\n'
  printf 'Title                       :ISO-MME example (pyisomme test data)\n'
  printf 'Number of channels          :1\n'
  echo "=== Channel/test.chn"
  printf 'Instrumentation standard    :SAEJ211, issued 1992\nNumber of channels          :1\n'
  printf 'Name of channel 001         :24NECKUP00P2MOZP\n'
  echo "=== Channel/test.001"
  mme_001 g AC
} > "$out/mme/folder-one-channel"

# Shards: a run split in two (both scenarios, 12 samples), one in three,
# and one whole shard with the Sobol runs.
tmp=$(mktemp -d)
case_file=templates/brach2003-uncertainty.ini
mc() { "$bin" montecarlo "$case_file" --no-figures --quiet "$@"; }
mc --scenario all --samples 12 --shard 0/2 -o "$tmp/a"
mc --scenario all --samples 12 --shard 1/2 -o "$tmp/b"
mc --samples 9 --shard 0/3 -o "$tmp/c0"
mc --samples 9 --shard 1/3 -o "$tmp/c1"
mc --samples 9 --shard 2/3 -o "$tmp/c2"
mc --samples 6 --sobol --shard 0/1 -o "$tmp/s"
{ echo "=== s0.shard"; cat "$tmp/a"; echo; echo "=== s1.shard"; cat "$tmp/b"; } > "$out/shard/two-of-two"
{ echo "=== s1.shard"; cat "$tmp/c1"; echo; echo "=== s2.shard"; cat "$tmp/c2"; echo;
  echo "=== s0.shard"; cat "$tmp/c0"; } > "$out/shard/three-any-order"
{ echo "=== s0.shard"; cat "$tmp/s"; } > "$out/shard/one-sobol"
rm -rf "$tmp"
ls -l "$out/ev5" "$out/mme" "$out/shard"
