#!/usr/bin/env bash
# Fails if any tracked C++ file differs from what clang-format (repo .clang-format) would write.
set -euo pipefail
cd "$1"
mapfile -t files < <(git ls-files '*.hpp' '*.cpp' '*.h' '*.c' 2>/dev/null || true)
if ((${#files[@]} == 0)); then
  # not a git checkout (e.g. a source tarball): check everything under the source folders
  mapfile -t files < <(find include src apps tests -name '*.hpp' -o -name '*.cpp' -o -name '*.h' -o -name '*.c')
fi
bad=0
for f in "${files[@]}"; do
  [[ -f "$f" ]] || continue
  if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then
    echo "not formatted: $f (run: clang-format -i $f)"
    bad=1
  fi
done
echo "checked ${#files[@]} files"
exit $bad
