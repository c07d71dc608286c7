#!/usr/bin/env bash
# Regenerates the README's table of configuration keys from the option structs' field lists
# (`satstereo config --markdown`), between its config-keys markers. Usage: scripts/update_readme_keys.sh [SATSTEREO]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cli="${1:-$root/build/apps/satstereo/satstereo}"
table="$(mktemp)"
trap 'rm -f "$table" "$root/README.md.new"' EXIT
"$cli" config --markdown > "$table"
awk -v table="$table" '
  /^<!-- config-keys:end/ { while ((getline line < table) > 0) print line; skipping = 0 }
  !skipping { print }
  /^<!-- config-keys:begin/ { skipping = 1 }
' "$root/README.md" > "$root/README.md.new"
mv "$root/README.md.new" "$root/README.md"
