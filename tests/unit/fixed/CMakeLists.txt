# Fixed-point scalar: dual tests, GoogleTest on host and the same source under QEMU
# on the target board (mps2-an385 = Cortex-M3 without FPU is the one that matters).
fw_add_dual_test(fixed_test SOURCES fixed_test.cpp LIBS fw_core fw_timing)

# Host closed loops, fixed-point controller vs double plant, per landed system.
if(NOT FW_TARGET)
  set(_cl_defs "")
  set(_cl_libs fw_core)
  foreach(sys robot wing uuv)
    if(TARGET sim_scen_${sys})
      string(TOUPPER ${sys} _SYS)
      list(APPEND _cl_defs FIXED_CL_${_SYS})
      list(APPEND _cl_libs sim_scen_${sys})
    endif()
  endforeach()
  if(_cl_defs)
    fw_add_host_test(fixed_closed_loop_test SOURCES closed_loop_fixed_test.cpp LIBS ${_cl_libs} LABELS closed_loop)
    target_compile_definitions(fixed_closed_loop_test PRIVATE ${_cl_defs})
  endif()
endif()

# Robot node replay bench (host: fixed and float vs double; target: BENCH_SCALAR + SysTick
# instruction counts). Fixed point on the Cortex-M3, float on the Cortex-M4F.
if(TARGET fw_app_robot)
  fw_add_dual_test(fixed_bench_robot_test SOURCES bench_robot_test.cpp LIBS fw_app_robot)
  target_include_directories(fixed_bench_robot_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(FW_TARGET AND FW_BOARD STREQUAL "mps2-an386")
    target_compile_definitions(fixed_bench_robot_test PRIVATE BENCH_SCALAR=float)
  endif()
endif()
if(FW_TARGET AND TARGET fw_app_robot)
  fw_add_image(fixed_robot_node_image SOURCES robot_node_image.cpp LIBS fw_app_robot)
  if(FW_BOARD STREQUAL "mps2-an386")
    target_compile_definitions(fixed_robot_node_image PRIVATE BENCH_SCALAR=float)
  endif()
  add_test(NAME fixed_robot_node_image@${FW_BOARD}
           COMMAND ${PROJECT_SOURCE_DIR}/toolchain/qemu-run.sh ${FW_BOARD} $<TARGET_FILE:fixed_robot_node_image>)
  set_tests_properties(fixed_robot_node_image@${FW_BOARD} PROPERTIES LABELS "target;qemu;${FW_BOARD}" TIMEOUT 600)
endif()

# Step cost of the wing and UUV controllers (fixed on M3, float on M4F; host: float smoke).
if(TARGET fw_control_wing AND TARGET fw_control_uuv)
  fw_add_dual_test(fixed_step_cost_test SOURCES bench_cost_test.cpp LIBS fw_control_wing fw_control_uuv fw_timing)
  if(FW_TARGET AND FW_BOARD STREQUAL "mps2-an385")
    target_compile_definitions(fixed_step_cost_test PRIVATE WING_SCALAR=fw::WingFixed UUV_SCALAR=fw::UuvFixed)
  endif()
endif()

# Wing in fixed point (host): open-loop replay of the double closed loop's sensor words into
# WingNode<fw::WingFixed> / <float>, command deviation from double (docs/fixed/wing.md).
if(NOT FW_TARGET AND TARGET sim_scen_wing)
  fw_add_host_test(fixed_wing_replay_test SOURCES wing_replay_test.cpp LIBS fw_app_wing sim_plant_wing sim_scen_wing)
  target_compile_definitions(fixed_wing_replay_test PRIVATE WING_TABLE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()
# Wing node replay bench (host: fixed and float vs double; target: BENCH_SCALAR + SysTick
# instruction counts): fixed point on the Cortex-M3, float on the Cortex-M4F.
if(TARGET fw_app_wing)
  fw_add_dual_test(fixed_wing_bench_test SOURCES wing_bench_test.cpp LIBS fw_app_wing)
  target_include_directories(fixed_wing_bench_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(FW_TARGET AND FW_BOARD STREQUAL "mps2-an386")
    target_compile_definitions(fixed_wing_bench_test PRIVATE BENCH_SCALAR=float)
  endif()
endif()

# UUV node replay bench (the scaled fixed-point law, docs/fixed/uuv.md): host fixed/float vs
# double on recorded navigation words; target: fixed point on the Cortex-M3, float on the
# Cortex-M4F, with instruction counts.
if(TARGET fw_app_uuv)
  fw_add_dual_test(fixed_uuv_bench_test SOURCES uuv_bench_test.cpp LIBS fw_app_uuv)
  target_include_directories(fixed_uuv_bench_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(FW_TARGET AND FW_BOARD STREQUAL "mps2-an386")
    target_compile_definitions(fixed_uuv_bench_test PRIVATE BENCH_SCALAR=float)
  endif()
endif()
