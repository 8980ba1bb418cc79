#!/usr/bin/env bash
# The layer rule on #include lines (docs/architecture.md):
#   scenes <- io <- {render, vision, calib} <- pipeline
# Each part may include only the parts listed for it; exits 1 naming every
# line that breaks the rule. (cmake/SgcalLayers.cmake checks the links.)
set -u
src=${1:?usage: check_layers.sh SOURCE_DIR}
declare -A allowed=(
  [scenes]="scenes"
  [io]="scenes io"
  [render]="scenes io render"
  [vision]="scenes io vision"
  [calib]="scenes io calib"
)
bad=0
for part in "${!allowed[@]}"; do
  while IFS= read -r hit; do
    [ -n "$hit" ] || continue
    inc=$(sed -E 's/.*#include "([a-z_]+)\/.*/\1/' <<<"$hit")
    case " ${allowed[$part]} " in
      *" $inc "*) ;;
      *) echo "layer rule broken: $part/ includes $inc/: $hit"; bad=1 ;;
    esac
  done < <(grep -nE '^#include "[a-z_]+/' "$src/$part"/*.h "$src/$part"/*.cc 2>/dev/null)
done
[ "$bad" = 0 ] && echo "layers: scenes <- io <- {render, vision, calib} <- pipeline: every #include follows the rule"
exit "$bad"
