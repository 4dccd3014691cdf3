#!/usr/bin/env bash
# The C library exports the C API and nothing else: every defined dynamic symbol starts with cf_ (or
# is a CONTACTFUSE_ version node), and the API's entry points are there. A library that is missing or
# unreadable fails (nm's status is kept: pipefail), not passes for exporting nothing.
#   exports_check.sh LIBRARY [ENTRY...]   (ENTRY: more entry points that must be there)
set -euo pipefail
lib=$1
shift
symbols=$(nm -D --defined-only "$lib" | awk '{print $3}')
[ -n "$symbols" ] || { echo "$lib: no dynamic symbols"; exit 1; }
extra=$(printf '%s\n' "$symbols" | grep -v -e '^cf_' -e '^CONTACTFUSE_' -e '^$' || true)
if [ -n "$extra" ]; then
  echo "$lib exports symbols outside the C API:"
  printf '%s\n' "$extra" | head -20
  exit 1
fi
for entry in cf_integrator_create cf_integrator_destroy cf_add_cloud "$@"; do
  printf '%s\n' "$symbols" | grep -qx "$entry" || { echo "$lib does not export $entry"; exit 1; }
done
echo "$lib: $(printf '%s\n' "$symbols" | grep -c '^cf_') cf_ symbols, nothing else"
