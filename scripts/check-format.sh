#!/usr/bin/env bash
# Checks that every C++ source and header of the repository is formatted as .clang-format
# says (clang-format 14, Debian 12). Lists the files that differ and exits 1; exit 0 when
# all agree. Run by CTest (test SourceFormat). To format: scripts/check-format.sh --fix
set -euo pipefail
cd "$(dirname "$0")/.."
fmt=$(command -v clang-format-14 || command -v clang-format || true)
[[ -n "$fmt" ]] || { echo "check-format: clang-format not found (scripts/install-deps.sh installs it)" >&2; exit 1; }
mapfile -t files < <(find core segmentation surface outlets volume checks workflows tools bench tests \
  -type f \( -name '*.cpp' -o -name '*.h' \) | sort)
if [[ "${1:-}" == "--fix" ]]; then
  "$fmt" -i "${files[@]}"
  exit 0
fi
# One clang-format for all files (a process per file is 20x slower); its messages name
# each file that differs ("path:line:col: error: code should be clang-formatted").
log=$("$fmt" --dry-run -Werror "${files[@]}" 2>&1 >/dev/null || true)
mapfile -t bad < <(grep -oE '^[^:]+:[0-9]+:[0-9]+: error' <<<"$log" | cut -d: -f1 | sort -u)
if [[ ${#bad[@]} -eq 0 && -n "$log" ]]; then
  echo "check-format: clang-format failed: ${log%%$'\n'*}" >&2
  exit 1
fi
if [[ ${#bad[@]} -gt 0 ]]; then
  echo "check-format: ${#bad[@]} of ${#files[@]} files differ from .clang-format (scripts/check-format.sh --fix):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files agree with .clang-format"
