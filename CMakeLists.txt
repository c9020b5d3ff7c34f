# Host build of the portable firmware core: the Python extension `pengu._shim`.
cmake_minimum_required(VERSION 3.18)
project(pengu_shim LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(nanobind CONFIG REQUIRED)

# Every portable core source is compiled exactly as on the target, with
# warnings as errors; CONFIGURE_DEPENDS picks up new files on rebuild.
file(GLOB PENGU_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/src/core/*.cpp)
add_library(pengu_core STATIC ${PENGU_CORE_SOURCES})
target_include_directories(pengu_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/firmware/include)
target_compile_options(pengu_core PRIVATE -Wall -Wextra -Werror -fno-exceptions -fno-rtti)
set_target_properties(pengu_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB PENGU_SHIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/shim/*.cpp)
nanobind_add_module(_shim NB_STATIC ${PENGU_SHIM_SOURCES})
# the BNO055 read must round as numpy does, operation by operation: no fused multiply-add
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/firmware/shim/shim_bno055.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_link_libraries(_shim PRIVATE pengu_core)
install(TARGETS _shim LIBRARY DESTINATION pengu)

# The firmware's PlatformIO project, shipped inside the package so that
# `pengu flash` also works from an installed (non-editable) wheel:
# pengu/_firmware/{platformio.ini, firmware/src, firmware/include, protocol}.
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/platformio.ini DESTINATION pengu/_firmware)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/firmware/src ${CMAKE_CURRENT_SOURCE_DIR}/firmware/include
        DESTINATION pengu/_firmware/firmware)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/protocol/ DESTINATION pengu/_firmware/protocol)
