# Proof that the no-heap check bites: a deliberately allocating image is linked without the
# post-build check, and a test runs the check on it and expects it to FAIL.
if(FW_TARGET)
  fw_add_image(alloc_canary NO_HEAP_CHECK SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/canary/alloc_canary.cpp)
  add_test(NAME no_heap_check_bites
           COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:alloc_canary>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_no_heap.cmake)
  # Must fail for the right reason: the script runs and names the allocator it found.
  set_tests_properties(no_heap_check_bites PROPERTIES PASS_REGULAR_EXPRESSION "forbidden symbols in [^\n]*_Znwj[^\n]* malloc"
                       LABELS "target;heapcheck")
endif()

# Static analysis (clang-tidy + cppcheck) over firmware/ and hal/, part of every host suite.
if(NOT FW_TARGET AND NOT FW_SANITIZE)
  add_test(NAME static_analysis COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/static-analysis.sh ${PROJECT_BINARY_DIR}/static-analysis)
  set_tests_properties(static_analysis PROPERTIES LABELS "static" TIMEOUT 1200)
endif()
