#!/usr/bin/env bash
# The YAML that `scene show --yaml` prints validates, and prints back identically.
set -eu
sgcal=$1
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
"$sgcal" scene show --yaml > "$dir/a.yaml"
"$sgcal" scene validate "$dir/a.yaml"
"$sgcal" scene show --yaml "$dir/a.yaml" > "$dir/b.yaml"
cmp "$dir/a.yaml" "$dir/b.yaml"
"$sgcal" scene show > "$dir/a.txt"
"$sgcal" scene show "$dir/a.yaml" | tail -n +2 > "$dir/b.txt"
tail -n +2 "$dir/a.txt" | cmp - "$dir/b.txt"
