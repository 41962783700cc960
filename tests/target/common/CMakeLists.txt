# Target timing tests and the target replay. Run under QEMU by CTest.
#  - systick_calibration_test: proves 1 SysTick tick = 40 instructions under -icount shift=0.
#  - tick_scale_cost_test: instructions per tick-to-ns conversion at 25 MHz and 168 MHz.
#  - replay_<scenario>: a host run's sensor words through the node on the target, outputs
#    compared with the host's, instructions per period -> step_cost/<scenario>.json, then the
#    instruction budget gate (toolchain/budgets/instructions.json) and the proof that it bites.
if(NOT FW_TARGET)
  return()
endif()

fw_add_target_test(systick_calibration_test SOURCES systick_calibration_test.cpp
                   LIBS fw_timing hal_board LABELS timing)
fw_add_target_test(tick_scale_cost_test SOURCES tick_scale_cost_test.cpp
                   LIBS fw_timing hal_board LABELS timing)

# The CMSDK UART driver under `-serial none`; the same image is the echo server of the
# processor-in-the-loop tests below (run by toolchain/qemu-pil.sh with UART0 on a socket).
fw_add_target_test(uart_echo_test SOURCES uart_echo_test.cpp LIBS hal_board LABELS uart)
# The echo image with UART0 on a unix socket the test listens on: lines, all byte values and an
# 8 KiB burst come back byte-exact (tests/target/common/uart_echo_socket_test.py).
add_test(NAME uart_echo_socket@${FW_BOARD}
         COMMAND ${FW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/uart_echo_socket_test.py
                 --pil ${PROJECT_SOURCE_DIR}/toolchain/qemu-pil.sh --board ${FW_BOARD}
                 --elf $<TARGET_FILE:uart_echo_test> --timeout 90)
set_tests_properties(uart_echo_socket@${FW_BOARD} PROPERTIES LABELS "target;qemu;${FW_BOARD};uart;pil" TIMEOUT 120)

# Each node's flash image (firmware/images) on its UART with the test as the plant's end of the
# SLCAN link: boot answer, one frame of each command message per SYNC with the period's counter,
# malformed lines and frames counted and never a wrong command, the end report
# (tests/target/common/pil_image_test.py --system). wing_lco_node is the wing-u15-lco build:
# open loop over the test's 60 periods, so its command stays 0 while the node is not safe.
foreach(_img IN ITEMS robot:robot wing:wing wing_lco:wing uuv:uuv)
  string(REPLACE ":" ";" _pair ${_img})
  list(GET _pair 0 _name)
  list(GET _pair 1 _sys)
  if(TARGET ${_name}_node)
    add_test(NAME pil_image_${_name}@${FW_BOARD}
             COMMAND ${FW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/pil_image_test.py
                     --pil ${PROJECT_SOURCE_DIR}/toolchain/qemu-pil.sh --board ${FW_BOARD} --system ${_sys}
                     --elf $<TARGET_FILE:${_name}_node> --timeout 150)
    set_tests_properties(pil_image_${_name}@${FW_BOARD} PROPERTIES LABELS "target;qemu;${FW_BOARD};pil" TIMEOUT 180)
  endif()
endforeach()

# End to end through the CAN VM (label hil): cansend in the guest -> slcan on the guest's ttyS2
# -> unix socket -> UART0 of the echo image -> back into the guest as a received frame, then
# the round trip of 200 frames (tests/target/common/pil_slcan_e2e.py). The guest helper that
# attaches slcan and times the frames is an x86 static executable, built with the host compiler.
# One board only: the M3 build runs the same image and socket test, a second VM boot adds nothing.
if(FW_BOARD STREQUAL "mps2-an386")
  find_program(FW_HOST_CC NAMES gcc cc REQUIRED)
  set(_slcan_guest ${CMAKE_CURRENT_BINARY_DIR}/slcan_guest)
  add_custom_command(OUTPUT ${_slcan_guest}
    COMMAND ${FW_HOST_CC} -static -O2 -Wall -Wextra -Werror -o ${_slcan_guest}
            ${PROJECT_SOURCE_DIR}/sim_host/vm/slcan_guest.c
    DEPENDS ${PROJECT_SOURCE_DIR}/sim_host/vm/slcan_guest.c
    COMMENT "slcan_guest (x86-64, static): the CAN VM's serial-CAN helper")
  add_custom_target(slcan_guest ALL DEPENDS ${_slcan_guest})
  add_test(NAME pil_slcan_echo@${FW_BOARD}
           COMMAND ${FW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/pil_slcan_e2e.py
                   --run-vm ${PROJECT_SOURCE_DIR}/sim_host/vm/run_vm.sh --vm-cache ${PROJECT_SOURCE_DIR}/build/vmcache
                   --pil ${PROJECT_SOURCE_DIR}/toolchain/qemu-pil.sh --board ${FW_BOARD}
                   --elf $<TARGET_FILE:uart_echo_test> --guest-helper ${_slcan_guest}
                   --out ${CMAKE_CURRENT_BINARY_DIR}/pil_slcan_echo --frames 200 --timeout 170)
  set_tests_properties(pil_slcan_echo@${FW_BOARD} PROPERTIES LABELS "hil;pil;target;qemu;${FW_BOARD}" TIMEOUT 180)
endif()

if(NOT FW_BOARD STREQUAL "mps2-an386")
  return()  # the replay is the Cortex-M4F (float) build's; the M3 build gets it build too
endif()

# The host tool that records the scenarios: a host tree's timing_record when one is named
# (FW_TIMING_RECORD: the ci superbuild passes the one its host tree builds with the host
# preset's flags), else built here with the native compiler as a sub-project of this cross
# build (same sources, host preset flags, only the timing_record target).
set(FW_TIMING_RECORD "" CACHE FILEPATH "timing_record of a host build to record the replays with (empty: build one)")
if(FW_TIMING_RECORD)
  set(TIMING_RECORD ${FW_TIMING_RECORD})
  add_custom_target(timing_host_tools)  # the host tree that made FW_TIMING_RECORD builds it
else()
  include(ExternalProject)
  set(TIMING_TOOLS_DIR ${CMAKE_BINARY_DIR}/timing-host-tools)
  set(TIMING_RECORD ${TIMING_TOOLS_DIR}/sim_host/timing/timing_record)
  string(REPLACE ";" "$<SEMICOLON>" _systems "${FW_SYSTEMS}")
  ExternalProject_Add(timing_host_tools
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${TIMING_TOOLS_DIR}
    CMAKE_ARGS -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g"
               -DFW_SYSTEMS=${_systems} -DFW_WERROR=${FW_WERROR}
    BUILD_COMMAND ${CMAKE_COMMAND} --build ${TIMING_TOOLS_DIR} --target timing_record -j2
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    BUILD_BYPRODUCTS ${TIMING_RECORD})
endif()

set(TIMING_STEP_COST_DIR ${CMAKE_BINARY_DIR}/step_cost)
set(TIMING_BUDGETS ${PROJECT_SOURCE_DIR}/toolchain/budgets/instructions.json)
set(TIMING_TOOLS ${PROJECT_SOURCE_DIR}/toolchain/timing)

# timing_add_replay(<scenario> RIG_HEADER <h> RIG_TYPE <T> [LIBS ...] [STEPS n])
function(timing_add_replay scen)
  cmake_parse_arguments(R "" "RIG_HEADER;RIG_TYPE;STEPS" "LIBS" ${ARGN})
  if(NOT R_STEPS)
    set(R_STEPS 3000)
  endif()
  string(REPLACE "-" "_" id ${scen})
  set(_rec ${CMAKE_CURRENT_BINARY_DIR}/rec_${id}.cpp)
  set(_host ${CMAKE_CURRENT_BINARY_DIR}/rec_${id}.host.json)
  add_custom_command(OUTPUT ${_rec} ${_host}
    COMMAND ${TIMING_RECORD} ${scen} --steps ${R_STEPS} --out ${_rec} --host-json ${_host}
    DEPENDS timing_host_tools ${TIMING_RECORD}
    COMMENT "timing_record ${scen}: ${R_STEPS} host periods -> ${_rec}")
  fw_add_image(replay_${id} TEST SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/replay/replay_main.cpp ${_rec}
               LIBS fw_app fw_timing fw_core hal_if ${R_LIBS})
  target_include_directories(replay_${id} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/replay)
  target_compile_definitions(replay_${id} PRIVATE "REPLAY_RIG_HEADER=\"${R_RIG_HEADER}\""
                             "REPLAY_RIG_TYPE=${R_RIG_TYPE}" "REPLAY_SCALAR=float")
  set(_cost ${TIMING_STEP_COST_DIR}/${scen}.json)
  add_test(NAME replay_${scen}@${FW_BOARD}
           COMMAND ${FW_PYTHON} ${TIMING_TOOLS}/replay_report.py --runner ${PROJECT_SOURCE_DIR}/toolchain/qemu-run.sh
                   --board ${FW_BOARD} --elf $<TARGET_FILE:replay_${id}> --host-json ${_host}
                   --scenario ${scen} --runs 2 --out ${_cost})
  set_tests_properties(replay_${scen}@${FW_BOARD} PROPERTIES LABELS "target;qemu;timing;replay"
                       FIXTURES_SETUP cost_${id} TIMEOUT 900)
  add_test(NAME budget_${scen}@${FW_BOARD}
           COMMAND ${FW_PYTHON} ${TIMING_TOOLS}/check_budgets.py --budgets ${TIMING_BUDGETS} --cost ${_cost})
  set_tests_properties(budget_${scen}@${FW_BOARD} PROPERTIES LABELS "target;timing;budget"
                       FIXTURES_REQUIRED cost_${id})
endfunction()

timing_add_replay(fixture RIG_HEADER fixture_rig.hpp RIG_TYPE replay::FixtureRig STEPS 3000)

# The gate bites: the fixture's measured cost against a budget deliberately below it must fail,
# naming the scenario, the phase, the measured max and the budget.
add_test(NAME budget_gate_bites@${FW_BOARD}
         COMMAND ${FW_PYTHON} ${TIMING_TOOLS}/check_budgets.py --expect-fail
                 --budgets ${PROJECT_SOURCE_DIR}/toolchain/budgets/tightened_for_bite_test.json
                 --cost ${TIMING_STEP_COST_DIR}/fixture.json)
set_tests_properties(budget_gate_bites@${FW_BOARD} PROPERTIES LABELS "target;timing;budget"
  FIXTURES_REQUIRED cost_fixture
  PASS_REGULAR_EXPRESSION "OVER BUDGET fixture step: max [0-9]+ instructions > budget 100 \\(period [0-9]+\\)")

# Per-systems replays (each listed once its controller and rig exist).
foreach(sys IN LISTS FW_SYSTEMS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/replay/${sys}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/replay/${sys}.cmake)
  endif()
endforeach()
