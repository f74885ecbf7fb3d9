#!/bin/sh
# The paper's clown-fish showcase: a giant sea anemone (Heteractis magnifica) with two clown
# fish (Amphiprion ocellaris) and a few neighbours, placed by initial.csv on a 16 m crop of
# the bundled fringing reef 3 to 4 m deep, where the wave surge is strong. The clip is
# `reefcli render --time` frames of the `clownfish` view: the tentacles sway in the surge
# and part where a fish swims through them (docs/dynamics.md).
#
#   examples/clownfish/showcase.sh [OUT.gif] [WORKSPACE]
#
# Needs the environment `make demo` or `make test` sets up (.venv), or reefcli on the path.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-clownfish.gif}
work=${2:-showcase/reef}
reefcli=${REEFCLI:-reefcli}
command -v "$reefcli" >/dev/null 2>&1 || reefcli="$here/../../.venv/bin/reefcli"
"$reefcli" build --region 184,40,200,56 --initial "$here/initial.csv" --steps 0 --seed 1 \
    --out "$work" --quiet
"$reefcli" render "$work" --view clownfish --size 400x225 --frames 36 --fps 12 --out "$out"
