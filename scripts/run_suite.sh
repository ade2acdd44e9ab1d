#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# `make run`: the bundled benchmark suite — the cheap CI variant of every case in cases/ — through the chain each
# case asks for (simulate; film it as the experiment's camera would and measure the film with PIV; score every
# target against the paper), then the score table and where everything is.
set -euo pipefail
granbench=$(realpath "${1:-build/app/granbench}")
cd "$(dirname "$0")/.."
out=run/suite
status=0
"$granbench" suite cases --variant ci --out "$out" || status=$?
echo
echo "outputs in $out/<case>/: case.toml (as run), trajectory.h5 (H5MD), observables.csv, frames.h5 and piv.h5"
echo "  for filmed cases, pairs.csv for the pair collisions, scorecard.json, log.txt (docs/formats.md)"
echo "the suite's scorecard: $out/scorecard.json; the full benchmark: make suite (docs/compare.md)"
echo "every bundled experiment is a reconstruction from the paper's text: its films are not public (cases/README.md)"
exit "$status"
