#!/usr/bin/env bash
# No file of firmware/core or common includes an OS or libc I/O header: system headers must be
# freestanding C99 ones (float.h iso646.h limits.h stdarg.h stdbool.h stddef.h stdint.h), math.h
# (pure functions) or the ARM compiler intrinsics (arm_acle.h); quoted includes must be sc/ headers
# or files of the same directory. Usage: check_core_headers.sh SOURCE_DIR
set -euo pipefail
cd "$1"
allowed=" float.h iso646.h limits.h stdarg.h stdbool.h stddef.h stdint.h math.h arm_acle.h "
bad=0
files=0
while IFS= read -r f; do
  files=$((files + 1))
  while IFS=: read -r line inc; do
    name=$(printf '%s' "$inc" | sed -E 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]([^>"]*)[>"].*/\1/')
    case $inc in
      *'<'*)
        case $allowed in *" $name "*) continue ;; esac
        echo "$f:$line: includes <$name>, not a freestanding header"
        bad=$((bad + 1))
        ;;
      *)
        if [ -f "common/include/$name" ] || [ -f "firmware/core/include/$name" ] ||
          [ -f "$(dirname "$f")/$name" ]; then continue; fi
        echo "$f:$line: includes \"$name\", which is not a header of common/ or firmware/core"
        bad=$((bad + 1))
        ;;
    esac
  done < <(grep -n -E '^[[:space:]]*#[[:space:]]*include' "$f" || true)
done < <(find common firmware/core -name '*.c' -o -name '*.h' | sort)
echo "core headers: $files files, $bad forbidden includes"
[ "$files" -gt 0 ] || exit 1
[ "$bad" -eq 0 ]
