# Unit tests. Core tests are dual: GoogleTest on host, the same source under QEMU on target.
fw_add_dual_test(core_math_test
  SOURCES core/scalar_test.cpp core/float_math_test.cpp core/integrators_test.cpp core/filters_test.cpp
          core/quaternion_test.cpp core/saturation_test.cpp
  LIBS fw_core)

if(NOT FW_TARGET)
  fw_add_host_test(core_no_malloc_test SOURCES core/no_malloc_test.cpp LIBS fw_core)
endif()

foreach(area robot wing uuv can timing app fixed)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    if(area IN_LIST FW_ALL_SYSTEMS)
      fw_system_enabled(${area} _on)
      if(NOT _on)
        continue()
      endif()
    endif()
    add_subdirectory(${area})
  endif()
endforeach()
