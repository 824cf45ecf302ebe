#!/usr/bin/env bash
# Every external symbol that the core's libraries define starts with sc_ or SC_ (so the core can
# be linked into another firmware without clashes). Usage: check_symbols.sh NM LIBRARY.a...
set -euo pipefail
nm_tool=$1
shift
bad=0
total=0
for lib in "$@"; do
  # --defined-only --extern-only: "<value> <type> <name>" for each global definition.
  while read -r _ type name; do
    total=$((total + 1))
    case $name in
      sc_* | SC_*) ;;
      *)
        echo "$(basename "$lib"): external symbol '$name' (type $type) is not sc_/SC_-prefixed"
        bad=$((bad + 1))
        ;;
    esac
  done < <("$nm_tool" --defined-only --extern-only "$lib" | awk 'NF == 3')
done
echo "symbols: $total external definitions in $# libraries, $bad without the prefix"
[ "$total" -gt 0 ] || { echo "no symbols read: wrong nm or library?"; exit 1; }
[ "$bad" -eq 0 ]
