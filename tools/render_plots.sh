#!/usr/bin/env bash
# Render every SVG plot feeddrive writes to PNG, to look at them (or put them in a report).
#
# usage: tools/render_plots.sh [--run] [DIR]
#
#   --run  first write every plot the project writes, into DIR: the README's walkthrough
#          (modes, frf, synth, diagnose, identify) and every example (release build; the
#          `sweep` example takes about a minute, the others seconds)
#   DIR    where the SVGs are (default: out); each x.svg gets an x.png beside it
#
# Needs rsvg-convert (Debian/Ubuntu: apt-get install librsvg2-bin; macOS: brew install librsvg)
# and a sans-serif font (DejaVu Sans on Debian).
set -euo pipefail
cd "$(dirname "$0")/.."

run=0
if [[ "${1:-}" == "--run" ]]; then
    run=1
    shift
fi
dir="${1:-out}"

if ! command -v rsvg-convert >/dev/null; then
    echo "render_plots.sh: rsvg-convert not found (apt-get install librsvg2-bin)" >&2
    exit 2
fi

if [[ $run == 1 ]]; then
    cargo build --release --bins --examples
    fd=target/release/feeddrive
    # docs/img/modes.png and docs/img/bode.png are these two, rendered
    "$fd" modes --max-hz 1100 --positions-mm 50,100,150,200,250,300,350 --plot "$dir/modes.svg" >/dev/null
    "$fd" frf --input motor.torque --output motor.angle --to-hz 1100 \
        --out "$dir/frf.csv" --plot "$dir/bode.svg"
    "$fd" frf --input table.force.x --output table.accel.x --to-hz 1100 --log \
        --out "$dir/frf_accel.csv" --plot "$dir/bode_accel.svg"
    "$fd" synth --hide payload-mass=5 --out "$dir/measured.csv"
    "$fd" diagnose --measured "$dir/measured.csv" --out "$dir/diagnosis"
    "$fd" identify --measured "$dir/frf.csv" --from-hz 200 --to-hz 1100 --out "$dir/identify" >/dev/null
    # docs/img/beam_stabilisation.png and docs/img/beam_mac.png are these two, rendered
    # (rsvg-convert -w 1100 for the diagram)
    "$fd" identify --measured tests/data/uff/beam_accelerance_bin.uff --from-hz 10 --max-order 60 \
        --damping-tol 0.5 --poles 51.5,142,279,460,687,958 --out "$dir/beam" >/dev/null
    for ex in examples/*.rs; do
        name="$(basename "$ex" .rs)"
        echo "example $name"
        target/release/examples/"$name" >/dev/null
    done
    # the examples write under out/<name>/; bring them next to the rest when DIR is elsewhere
    if [[ "$dir" != "out" ]]; then
        for ex in examples/*.rs; do
            name="$(basename "$ex" .rs)"
            if [[ -d "out/$name" ]]; then
                mkdir -p "$dir/$name"
                cp out/"$name"/*.svg "$dir/$name/" 2>/dev/null || true
            fi
        done
    fi
fi

n=0
while IFS= read -r -d '' svg; do
    rsvg-convert --background-color=white "$svg" -o "${svg%.svg}.png"
    n=$((n + 1))
done < <(find "$dir" -name '*.svg' -print0 | sort -z)
echo "rendered $n plots under $dir/ to PNG"
