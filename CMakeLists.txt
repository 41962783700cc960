cmake_minimum_required(VERSION 3.25)
project(lonkar_fw VERSION 0.1.0 LANGUAGES C CXX ASM)

# ---------------------------------------------------------------------------------------
# One tree, two kinds of build:
#   host   : native; controller cores (double/float), HAL over SocketCAN, plant simulators,
#            the `hil` runner, GoogleTest suites.
#   target : arm-none-eabi (toolchain/arm-none-eabi.cmake, FW_BOARD = mps2-an386|mps2-an385);
#            cores, codec and nodes as flash images + semihosting test ELFs run under QEMU.
# ---------------------------------------------------------------------------------------
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

set(FW_ALL_SYSTEMS robot wing uuv)
set(FW_SYSTEMS "${FW_ALL_SYSTEMS}" CACHE STRING "Systems to configure (subset of robot;wing;uuv)")
option(FW_WERROR "Warnings are errors" ON)
option(FW_SANITIZE "Build host code with ASan+UBSan" OFF)

if(CMAKE_CROSSCOMPILING)
  set(FW_TARGET ON)
else()
  set(FW_TARGET OFF)
endif()

set(FW_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy/scipy/matplotlib (Debian's)")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
include(toolchain/cmake/fw.cmake)

enable_testing()

add_subdirectory(firmware)
add_subdirectory(hal)
if(NOT FW_TARGET)
  add_subdirectory(sim_host)
endif()
add_subdirectory(tests)
add_subdirectory(toolchain)

# CI superbuild (preset `ci`): CMake workflows are tied to one configure preset, so the ci
# workflow configures the host build here and drives the other presets as sub-builds in
# build/<preset>; each sub-build's CTest suite runs as one test of this tree.
option(FW_CI_SUPERBUILD "Also build and test host-asan, cortex-m4f, cortex-m3 as sub-builds" OFF)
if(FW_CI_SUPERBUILD AND NOT FW_TARGET)
  include(toolchain/cmake/superbuild.cmake)
endif()
