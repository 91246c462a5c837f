#!/bin/sh
# image_size.sh <size-tool> <image.elf> <flash-budget> <ram-budget> [--report]
# Flash = text + data (the initial values of .data live in flash);
# RAM = data + bss (the stack is a NOLOAD section, counted in bss).
# Without --report: exits 1 when either exceeds its budget (the size.* tests).
set -eu
size_tool=$1
elf=$2
flash_budget=$3
ram_budget=$4
mode=${5:-check}
set -- $("$size_tool" -B "$elf" | awk 'NR == 2 { print $1, $2, $3 }')
text=$1
data=$2
bss=$3
flash=$((text + data))
ram=$((data + bss))
name=$(basename "$elf")
echo "image $name: flash $flash B of $flash_budget (text $text + data $data), RAM $ram B of $ram_budget (data $data + bss/stack $bss)"
[ "$mode" = "--report" ] && exit 0
status=0
if [ "$flash" -gt "$flash_budget" ]; then echo "FAIL: flash over budget by $((flash - flash_budget)) B"; status=1; fi
if [ "$ram" -gt "$ram_budget" ]; then echo "FAIL: RAM over budget by $((ram - ram_budget)) B"; status=1; fi
[ $status -eq 0 ] && echo "OK: within budget"
exit $status
