#!/bin/sh
# check_no_heap.sh <nm> <image.elf>
# The link check of every firmware image: the image must contain no heap
# (malloc & co., _sbrk, operator new/delete), no exception runtime and no
# RTTI. Lists every offending symbol and exits 1; exits 0 on a clean image.
set -eu
nm_tool=$1
elf=$2
[ -f "$elf" ] || { echo "FAIL: $elf: no such image"; exit 2; }

# Demangled (-C) names, one symbol per line: "<addr> <type> <name>" or
# "         U <name>" for undefined ones (there should be none in a linked ELF).
symbols=$("$nm_tool" -C "$elf") || { echo "FAIL: $nm_tool could not read $elf"; exit 2; }

# Whole C names (the newlib reentrant variants included) ...
c_names='malloc|free|calloc|realloc|memalign|aligned_alloc|posix_memalign|valloc|pvalloc|_sbrk|_sbrk_r|sbrk|_malloc_r|_free_r|_calloc_r|_realloc_r|_memalign_r|__malloc_lock|__cxa_throw|__cxa_rethrow|__cxa_allocate_exception|__cxa_free_exception|__cxa_begin_catch|__cxa_end_catch|__gxx_personality_v0|__gxx_personality_sj0|_Unwind_Resume|__cxa_get_globals'
# ... and demangled C++ names, matched as substrings.
cxx_names='operator new|operator delete|typeinfo for |typeinfo name for |vtable for __cxxabiv1::|std::bad_alloc|std::terminate'

offenders=$(printf '%s\n' "$symbols" | awk -v c="^($c_names)\$" -v x="($cxx_names)" '
  { name = $0; sub(/^[0-9a-fA-F]* *[A-Za-z] /, "", name); sub(/^ +[A-Za-z] /, "", name)
    if (name ~ c || name ~ x) print "  " $0 }')

if [ -n "$offenders" ]; then
  echo "FAIL: $(basename "$elf"): forbidden symbol(s) (heap, exceptions or RTTI):"
  printf '%s\n' "$offenders"
  exit 1
fi
echo "OK: $(basename "$elf"): no heap, exception or RTTI symbols ($(printf '%s\n' "$symbols" | wc -l) symbols checked)"
