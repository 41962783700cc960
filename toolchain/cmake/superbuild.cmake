# Sub-builds of the ci workflow. Each uses its own preset (same binary dir as
# `cmake --preset <name>`), is rebuilt on every build of this tree, and contributes one
# CTest entry that runs its whole suite (its tests are listed in that test's output).
include(ExternalProject)
string(REPLACE ";" "$<SEMICOLON>" _systems "${FW_SYSTEMS}")
foreach(sub host-asan cortex-m4f cortex-m3)
  set(_bin ${PROJECT_SOURCE_DIR}/build/${sub})
  # The Cortex-M4F build records its replays with timing_record, a host tool. This tree builds
  # the same tool with the same flags, so the sub-build takes it instead of compiling a second
  # host tree of its own (tests/target/common/CMakeLists.txt, FW_TIMING_RECORD).
  set(_extra "")
  set(_deps "")
  if(sub STREQUAL "cortex-m4f")
    set(_extra -DFW_TIMING_RECORD=$<TARGET_FILE:timing_record>)
    set(_deps DEPENDS timing_record)
  endif()
  ExternalProject_Add(sub_${sub}
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${_bin}
    ${_deps}
    CONFIGURE_COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR} --preset ${sub} -DFW_SYSTEMS=${_systems} ${_extra}
    BUILD_COMMAND ${CMAKE_COMMAND} --build ${_bin} -j2
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    USES_TERMINAL_BUILD ON)
  add_test(NAME suite@${sub} COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${_bin} --output-on-failure -j2
                                     --timeout 1800 -LE demo)
  set_tests_properties(suite@${sub} PROPERTIES LABELS "suite;${sub}" TIMEOUT 3600)
endforeach()
# Serialise the sub-builds (2 cores): m4f after asan, m3 after m4f.
ExternalProject_Add_StepDependencies(sub_cortex-m4f configure sub_host-asan)
ExternalProject_Add_StepDependencies(sub_cortex-m3 configure sub_cortex-m4f)
