# Firmware images and target tests (cross builds only).
#
#   phalanx_add_firmware(<name> SOURCES ... [LIBS ...] [STACK_SIZE <bytes>]
#                        [FLASH_BUDGET <bytes>] [RAM_BUDGET <bytes>] [EXPECT_HEAP])
#     An ELF image <name>.elf (+ <name>.elf.map) linked with the board, its
#     size printed after every link, and two ctest tests:
#       link.<name>  no heap / exception / RTTI symbols (tests/target/check_no_heap.sh)
#       size.<name>  flash and RAM within budget (default: PHALANX_FLASH_BUDGET,
#                    PHALANX_RAM_BUDGET)
#     EXPECT_HEAP marks the deliberately bad image of the negative test.
#
#   phalanx_add_target_test(<name> SOURCES ... [LIBS ...] [TIMEOUT <s>] [LABELS ...] [NO_HARNESS])
#     A firmware image linked with the tests/target harness (its main()
#     runs every TEST) and a ctest test target.<name> that boots it in
#     qemu-system-arm; pass = exit status 0 (= no failed test).
#
#   phalanx_check_all_images()
#     Call last: gives every executable of the build that did not come
#     through phalanx_add_firmware (e.g. one a board defines itself) its
#     link and size tests too, so that "every image" holds by construction.

set(PHALANX_FLASH_BUDGET 262144 CACHE STRING "Flash budget per image (bytes), checked by the size.* tests")
set(PHALANX_RAM_BUDGET 131072 CACHE STRING "RAM budget per image incl. stack (bytes), checked by the size.* tests")
set(PHALANX_STACK_SIZE 8192 CACHE STRING "Main stack size of the images (bytes)")
set(PHALANX_QEMU_TIMEOUT 60 CACHE STRING "Timeout of one QEMU target test (s)")

find_program(PHALANX_QEMU qemu-system-arm)

set(_phalanx_target_dir ${CMAKE_CURRENT_LIST_DIR})

function(_phalanx_image_checks name)
  cmake_parse_arguments(ARG "EXPECT_HEAP;NO_POST_BUILD" "FLASH_BUDGET;RAM_BUDGET" "" ${ARGN})
  if(NOT ARG_FLASH_BUDGET)
    set(ARG_FLASH_BUDGET ${PHALANX_FLASH_BUDGET})
  endif()
  if(NOT ARG_RAM_BUDGET)
    set(ARG_RAM_BUDGET ${PHALANX_RAM_BUDGET})
  endif()
  set(check_no_heap ${PROJECT_SOURCE_DIR}/tests/target/check_no_heap.sh)
  set(image_size ${_phalanx_target_dir}/image_size.sh)
  set_property(TARGET ${name} PROPERTY PHALANX_IMAGE_CHECKED TRUE)
  if(NOT ARG_NO_POST_BUILD)
    add_custom_command(TARGET ${name} POST_BUILD
      COMMAND sh ${image_size} ${CMAKE_SIZE} $<TARGET_FILE:${name}> ${ARG_FLASH_BUDGET} ${ARG_RAM_BUDGET} --report
      VERBATIM)
  endif()
  if(ARG_EXPECT_HEAP)
    # The negative test: the checker must find the heap in this image.
    add_test(NAME link.${name}.detects_heap COMMAND sh ${check_no_heap} ${CMAKE_NM} $<TARGET_FILE:${name}>)
    set_tests_properties(link.${name}.detects_heap PROPERTIES
      PASS_REGULAR_EXPRESSION "FAIL: .*forbidden symbol.*operator new" LABELS "link")
  else()
    add_test(NAME link.${name} COMMAND sh ${check_no_heap} ${CMAKE_NM} $<TARGET_FILE:${name}>)
    set_tests_properties(link.${name} PROPERTIES LABELS "link")
    add_test(NAME size.${name} COMMAND sh ${image_size} ${CMAKE_SIZE} $<TARGET_FILE:${name}>
      ${ARG_FLASH_BUDGET} ${ARG_RAM_BUDGET})
    set_tests_properties(size.${name} PROPERTIES LABELS "size")
  endif()
endfunction()

function(phalanx_add_firmware name)
  cmake_parse_arguments(ARG "EXPECT_HEAP" "STACK_SIZE;FLASH_BUDGET;RAM_BUDGET" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_STACK_SIZE)
    set(ARG_STACK_SIZE ${PHALANX_STACK_SIZE})
  endif()
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${name} PRIVATE phalanx_board ${ARG_LIBS} phalanx_warnings)
  target_link_options(${name} PRIVATE -Wl,--defsym=__stack_size__=${ARG_STACK_SIZE})
  set(extra)
  if(ARG_EXPECT_HEAP)
    list(APPEND extra EXPECT_HEAP)
  endif()
  _phalanx_image_checks(${name} FLASH_BUDGET "${ARG_FLASH_BUDGET}" RAM_BUDGET "${ARG_RAM_BUDGET}" ${extra})
endfunction()

# The QEMU command line for an image of this build's board.
#  -icount shift=0   1 instruction = 1 ns of virtual time: timer readings
#                    count instructions, and runs are deterministic;
#    sleep=off       WFI jumps virtual time to the next timer event instead
#                    of waiting in real time (a 1 kHz loop runs at full speed);
#  -semihosting-config ...,chardev=stdout0  semihosting console on QEMU's
#                    stdout through an explicit chardev (without one, QEMU
#                    writes it to stderr);
#  -nographic with -serial none -monitor none: no window, and nothing else
#                    claims stdio (the monitor would otherwise sit on it).
function(phalanx_qemu_command out_var image)
  set(${out_var}
    ${PHALANX_QEMU} -machine ${PHALANX_QEMU_MACHINE} -cpu ${PHALANX_QEMU_CPU}
    -nographic -serial none -monitor none
    -chardev stdio,id=stdout0
    -semihosting-config enable=on,target=native,chardev=stdout0
    -icount shift=0,sleep=off
    -kernel ${image}
    PARENT_SCOPE)
endfunction()

function(phalanx_add_target_test name)
  cmake_parse_arguments(ARG "NO_HARNESS" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT ${PHALANX_QEMU_TIMEOUT})
  endif()
  set(libs ${ARG_LIBS})
  if(NOT ARG_NO_HARNESS)
    list(APPEND libs phalanx_ttest)
  endif()
  phalanx_add_firmware(${name} SOURCES ${ARG_SOURCES} LIBS ${libs})
  phalanx_qemu_command(cmd $<TARGET_FILE:${name}>)
  add_test(NAME target.${name} COMMAND ${cmd})
  set_tests_properties(target.${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "target;qemu;${ARG_LABELS}")
endfunction()

function(_phalanx_collect_executables dir out_var)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  set(found)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "EXECUTABLE")
      list(APPEND found ${t})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    _phalanx_collect_executables(${sub} sub_found)
    list(APPEND found ${sub_found})
  endforeach()
  set(${out_var} ${found} PARENT_SCOPE)
endfunction()

function(phalanx_check_all_images)
  _phalanx_collect_executables(${PROJECT_SOURCE_DIR} images)
  foreach(t IN LISTS images)
    get_target_property(checked ${t} PHALANX_IMAGE_CHECKED)
    if(NOT checked)
      message(STATUS "phalanx: image ${t} gets link/size checks from phalanx_check_all_images()")
      # POST_BUILD steps can only be attached in the target's own directory.
      _phalanx_image_checks(${t} NO_POST_BUILD)
    endif()
  endforeach()
endfunction()
