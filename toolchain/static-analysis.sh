#!/usr/bin/env bash
# Static analysis of firmware/ and hal/ (the code that ships): clang-tidy over every header
# (each through a one-line translation unit, so header-only cores are analysed) and every
# source, and cppcheck over the sources. Exit status non-zero on any finding.
#   toolchain/static-analysis.sh [workdir]
set -uo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$src/build/static-analysis}
mkdir -p "$work"
cd "$src"

incs=()
for d in $(find firmware hal -type d -name include | sort); do incs+=("-I$src/$d"); done
flags=(-std=c++17 -x c++ "${incs[@]}" -isystem /usr/include/eigen3 -DEIGEN_RUNTIME_NO_MALLOC
       -DEIGEN_GEMM_TO_COEFFBASED_THRESHOLD=10000 -Wall -Wextra)
checks='-*,clang-analyzer-*,-clang-analyzer-optin.*,bugprone-*,-bugprone-easily-swappable-parameters,-bugprone-narrowing-conversions,-bugprone-implicit-widening-of-multiplication-result,performance-*,-performance-unnecessary-value-param,cppcoreguidelines-no-malloc,cppcoreguidelines-owning-memory,cppcoreguidelines-pro-type-reinterpret-cast,misc-redundant-expression,misc-unused-using-decls'
# Reinterpret casts are the board code's business (registers, vector table): allowed there.
status=0
n=0
# Headers (board-only headers and the flash images use target inline asm: they are built by the
# target trees with -Werror, not analysed here).
for h in $(find firmware hal -name '*.hpp' -not -path 'hal/board/*' -not -path 'hal/linux/*' -not -path 'firmware/images/*' | sort); do
  tu="$work/$(echo "$h" | tr '/.' '__').cpp"
  echo "#include \"$src/$h\"" > "$tu"
  out=$(clang-tidy --quiet --checks="$checks,-cppcoreguidelines-pro-type-reinterpret-cast" --warnings-as-errors='*' \
        --header-filter="^$src/(firmware|hal)/" "$tu" -- "${flags[@]}" 2>&1)
  rc=$?
  n=$((n + 1))
  if [ $rc -ne 0 ]; then
    echo "clang-tidy: $h"; echo "$out" | grep -E "warning:|error:" | head -20; status=1
  fi
done
for s in $(find firmware hal -name '*.cpp' -not -path 'hal/board/*' -not -path 'firmware/images/*' | sort); do
  # POSIX socket calls take struct sockaddr*: the casts in hal/linux are that API's, not ours.
  c="$checks"
  case "$s" in hal/linux/*) c="$checks,-cppcoreguidelines-pro-type-reinterpret-cast" ;; esac
  extra=()
  # A core's instances.cpp is built only by the host tree, where fw_core defines
  # FW_CORES_EXPLICIT (fw/core/core_instances.hpp): analyse it as it is compiled.
  case "$s" in firmware/control/*/src/instances.cpp) extra=(-DFW_CORES_EXPLICIT) ;; esac
  out=$(clang-tidy --quiet --checks="$c" --warnings-as-errors='*' \
        --header-filter="^$src/(firmware|hal)/" "$s" -- "${flags[@]}" "${extra[@]}" 2>&1)
  rc=$?
  n=$((n + 1))
  if [ $rc -ne 0 ]; then
    echo "clang-tidy: $s"; echo "$out" | grep -E "warning:|error:" | head -20; status=1
  fi
done
srcs=$(find firmware hal -name '*.cpp' | sort)
if [ -n "$srcs" ]; then
  cppcheck --std=c++17 --language=c++ --enable=warning,performance,portability --error-exitcode=1 \
    --inline-suppr --quiet --suppress=missingIncludeSystem --suppress=missingInclude \
    "${incs[@]}" $srcs || status=1
fi
echo "static analysis: $n translation units checked with clang-tidy, cppcheck on $(echo "$srcs" | grep -c . ) sources: $([ $status -eq 0 ] && echo clean || echo FINDINGS)"
exit $status
