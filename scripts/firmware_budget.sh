#!/usr/bin/env bash
# The firmware image's budgets (issue 16), on the release ELF:
# - flash = .vector_table + .text + .rodata + .data (the initial values of .data are in flash)
#   at most FLASH_BUDGET bytes;
# - static RAM = .data + .bss + .uninit at most RAM_BUDGET bytes;
# - no panic path linked: none of core::panicking::*, panic_bounds_check, the slice index
#   failures, panic_const_*, assert_failed, unwrap_failed, expect_failed in the symbol table.
#   KNOWN_PANICS (an extended regex, default none) names the panic symbols an image is known
#   to link today (the serial image's, docs/firmware.md): they are listed, and any other
#   panic symbol fails.
# Prints the sizes; exits 1 on any failure. Usage: scripts/firmware_budget.sh ELF
set -euo pipefail

elf=${1:?usage: firmware_budget.sh ELF}
FLASH_BUDGET=${FLASH_BUDGET:?set FLASH_BUDGET (bytes)}
RAM_BUDGET=${RAM_BUDGET:-16384}
KNOWN_PANICS=${KNOWN_PANICS:-}

sizes=$(size -A "$elf")
section() { awk -v s="$1" '$1 == s { print $2; found = 1 } END { if (!found) print 0 }' <<<"$sizes"; }
flash=$(( $(section .vector_table) + $(section .text) + $(section .rodata) + $(section .data) ))
ram=$(( $(section .data) + $(section .bss) + $(section .uninit) ))
echo "firmware flash: $flash B (.vector_table $(section .vector_table), .text $(section .text), .rodata $(section .rodata), .data $(section .data)); budget $FLASH_BUDGET B"
echo "firmware static RAM: $ram B (.data $(section .data), .bss $(section .bss), .uninit $(section .uninit)); budget $RAM_BUDGET B"

fail=0
if (( flash > FLASH_BUDGET )); then echo "FAIL: flash $flash B > $FLASH_BUDGET B"; fail=1; fi
if (( ram > RAM_BUDGET )); then echo "FAIL: static RAM $ram B > $RAM_BUDGET B"; fail=1; fi

panics=$(nm -C "$elf" | grep -E 'core::panicking::|panic_bounds_check|slice_index_fail|slice_(start|end)_index_len_fail|slice_index_order_fail|panic_const_|assert_failed|unwrap_failed|expect_failed' || true)
if [[ -n $KNOWN_PANICS && -n $panics ]]; then
    known=$(grep -E -- "$KNOWN_PANICS" <<<"$panics" || true)
    panics=$(grep -v -E -- "$KNOWN_PANICS" <<<"$panics" || true)
    echo "firmware panic paths known (KNOWN_PANICS): $(awk '{ print $3 }' <<<"$known" | paste -sd' ')"
fi
if [[ -n $panics ]]; then
    echo "FAIL: panic paths linked:"
    echo "$panics"
    fail=1
else
    echo "firmware panic paths: none linked${KNOWN_PANICS:+ but the known ones}"
fi
exit $fail
