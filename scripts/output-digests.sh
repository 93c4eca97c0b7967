#!/usr/bin/env bash
# Runs every shipped scenario through every command, and `hopsim paper`, into a scratch folder
# and prints one line per data file (CSV, JSON, Markdown, printed tables): its SHA-256 and path.
# Compare with the committed list to show that a change leaves every result byte-identical:
#   scripts/output-digests.sh | diff tests/golden/outputs.sha256 -
# Figures are not listed: their drawing is allowed to change; their data is in the CSVs.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/hopsim
# A fixed relative folder: printed paths are part of the compared output.
out=target/output-digests
rm -rf "$out"
mkdir -p "$out"
for s in scenarios/*.toml; do
  name=$(basename "$s" .toml)
  [ "$name" = athletes ] && continue
  "$bin" run "$s" --out "$out/run" --no-plots > "$out/$name.run.txt"
  "$bin" run "$s" --out "$out/run-json" --no-plots --json > "$out/$name.run.json"
  dynamics="numerical approximate geyer asymptotic"
  # The closed forms apply to the linear leg only.
  grep -q '^law = ' "$s" && dynamics=numerical
  # The bipedal model is integrated; its maps are on its sections (fixed points, continuation).
  bipedal=false
  grep -q '^model = "bipedal"' "$s" && dynamics=numerical && bipedal=true
  for d in $dynamics; do
    "$bin" fixed-points "$s" --dynamics "$d" > "$out/$name.fixed-points.$d.txt"
    "$bin" fixed-points "$s" --dynamics "$d" --json > "$out/$name.fixed-points.$d.json"
  done
  if $bipedal; then
    "$bin" continuation "$s" --param k-kn --from 8 --to 20 --out "$out/continuation" --no-plots --json > "$out/$name.continuation.json"
  else
    "$bin" return-map "$s" --dynamics all --out "$out/return-map" --no-plots --json > "$out/$name.return-map.json"
  fi
done
"$bin" stability scenarios/seyfarth2002.toml --dynamics all --out "$out/stability" --no-plots --quiet --json > "$out/seyfarth2002.stability.json"
"$bin" stability scenarios/seyfarth2002.toml --criterion steps --k-kn 10:40:7 --alpha0-deg 60:76:9 --out "$out/stability-steps" --no-plots --quiet --json > "$out/seyfarth2002.stability-steps.json"
"$bin" validity scenarios/seyfarth2002.toml --k-kn 10:40:7 --alpha0-deg 60:76:9 --out "$out/validity" --no-plots --quiet --json > "$out/seyfarth2002.validity.json"
"$bin" solve --vx 1.60 --vy 0.245 --alpha 0.50 > "$out/solve.txt"
"$bin" solve --vx 1.60 --vy 0.245 --alpha 0.50 --json > "$out/solve.json"
"$bin" paper --out "$out/paper" --no-plots > "$out/paper.txt"
cd "$out"
find . -type f \( -name '*.csv' -o -name '*.json' -o -name '*.md' -o -name '*.txt' \) | LC_ALL=C sort | xargs sha256sum
