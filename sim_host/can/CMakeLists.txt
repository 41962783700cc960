# sim_host/can: the plant node, the firmware node host executable and the orchestration of
# CAN runs (vcan or VM). One executable, can_hil, statically linked so that the very same
# binary runs on the host and inside the VM.
add_library(sim_can STATIC src/runtime.cpp src/plant_bus.cpp src/fault.cpp src/dbc.cpp src/text_files.cpp src/rtt.cpp)
target_include_directories(sim_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_can PUBLIC hal_linux hal_can fw_app fw_timing sim_common PRIVATE fw_warnings)
target_compile_definitions(sim_can PRIVATE SIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                           SIM_VM_CACHE="${PROJECT_SOURCE_DIR}/build/vmcache")
# The CAN VM's serial-CAN helper (--bus pil: attaches the slcan line discipline to the guest's
# ttyS2 and holds it open), a static x86-64 executable put into the VM's payload. Not under
# the sanitizers (they cannot link -static; the VM paths are not run there either).
if(NOT FW_SANITIZE)
  add_executable(slcan_guest ${PROJECT_SOURCE_DIR}/sim_host/vm/slcan_guest.c)
  target_link_options(slcan_guest PRIVATE -static)
  add_dependencies(sim_can slcan_guest)
  target_compile_definitions(sim_can PRIVATE SIM_SLCAN_GUEST="$<TARGET_FILE:slcan_guest>")
else()
  target_compile_definitions(sim_can PRIVATE SIM_SLCAN_GUEST="")
endif()

set(_can_sys_src src/main.cpp src/systems.cpp src/sys_fixture.cpp)
set(_can_sys_libs "")
set(_can_sys_defs "")
foreach(sys IN ITEMS robot wing uuv)
  if(TARGET sim_scen_${sys})
    # each system's scenario definition registers its CAN scenarios
    # (sim_host/scenarios/<sys>/register.cpp); src/sys_<sys>.cpp only where a system has one
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/sys_${sys}.cpp)
      list(APPEND _can_sys_src src/sys_${sys}.cpp)
    endif()
    list(APPEND _can_sys_libs sim_scen_${sys})
    string(TOUPPER ${sys} _S)
    list(APPEND _can_sys_defs SIM_CAN_HAS_${_S})
  endif()
endforeach()
add_executable(can_hil ${_can_sys_src})
target_link_libraries(can_hil PRIVATE sim_can ${_can_sys_libs} fw_warnings)
target_compile_definitions(can_hil PRIVATE ${_can_sys_defs})
option(FW_CAN_STATIC "Link can_hil statically (needed to run it inside the VM)" ON)
if(FW_CAN_STATIC AND NOT FW_SANITIZE)
  target_link_options(can_hil PRIVATE -static)
endif()
set(SIM_CAN_HIL_EXE $<TARGET_FILE:can_hil> CACHE INTERNAL "")

# The DBC generated from the protocol table.
add_custom_target(can_dbc COMMAND can_hil dbc > ${CMAKE_CURRENT_BINARY_DIR}/lonkar.dbc
                  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/lonkar.dbc)

# Bridge for the hil runner (sim_host/hil links it when present: `--bus vcan:IF|vm|auto`).
add_library(sim_can_hil STATIC src/hil_bridge.cpp)
target_include_directories(sim_can_hil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/sim_host/hil)
target_link_libraries(sim_can_hil PUBLIC sim_can PRIVATE fw_warnings)
target_compile_definitions(sim_can_hil PRIVATE SIM_CAN_HIL_EXE="$<TARGET_FILE:can_hil>"
                           SIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SIM_PYTHON="${FW_PYTHON}")
