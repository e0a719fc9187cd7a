#!/usr/bin/env bash
# Renders docs/images/*.dot with Graphviz (deploy/setup.sh installs graphviz) to an SVG and a
# PNG next to each; the rendered images are committed so that the docs show them without
# Graphviz.  Usage: docs/images/render.sh
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
command -v dot >/dev/null || { echo "render.sh: dot not found (apt-get install graphviz)" >&2; exit 1; }
for src in "$here"/*.dot; do
  base=${src%.dot}
  dot -Tsvg "$src" -o "$base.svg"
  dot -Tpng -Gdpi=110 "$src" -o "$base.png"
  echo "$base.svg $base.png"
done
