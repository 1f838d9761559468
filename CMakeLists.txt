cmake_minimum_required(VERSION 3.18)
project(stsbio_shim LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
find_package(Simbody 3.7 REQUIRED CONFIG)

pybind11_add_module(_shim NO_EXTRAS
    shim/main.cpp
    shim/functions.cpp
    shim/system_builder.cpp
    shim/joint_mapping.cpp
    shim/kinematics.cpp
    shim/dynamics.cpp
    shim/reactions.cpp
    shim/paths.cpp
    shim/forces.cpp
    shim/contact_geometry.cpp
    shim/contact_broadphase.cpp
    shim/contact_force.cpp
    shim/integrator.cpp
    shim/direct_couplers.cpp)
target_link_libraries(_shim PRIVATE SimTKsimbody SimTKmath SimTKcommon)
target_compile_options(_shim PRIVATE -O2 -Wno-deprecated-declarations)

# --- NDEBUG must match the installed Simbody --------------------------------------------
# Simbody's State/Array_ layouts differ with and without NDEBUG.  Debian's libsimbody-dev is
# built with build type "None" (dpkg-buildflags: -O2 -g, no NDEBUG); a shim compiled with
# NDEBUG against it segfaults (e.g. in State::updU).  AUTO: if the imported Simbody target
# offers only Debug/None configurations we compile with -UNDEBUG; if it offers Release,
# RelWithDebInfo or MinSizeRel (NDEBUG builds) we keep NDEBUG.
set(STSBIO_SIMBODY_NDEBUG "AUTO" CACHE STRING "Simbody built with NDEBUG: AUTO, ON or OFF")
set(_simbody_ndebug OFF)
if(STSBIO_SIMBODY_NDEBUG STREQUAL "AUTO")
    get_target_property(_cfgs SimTKsimbody IMPORTED_CONFIGURATIONS)
    foreach(_c IN LISTS _cfgs)
        if(_c MATCHES "^(RELEASE|RELWITHDEBINFO|MINSIZEREL)$")
            set(_simbody_ndebug ON)
        endif()
    endforeach()
    message(STATUS "stsbio: Simbody imported configurations '${_cfgs}' -> NDEBUG=${_simbody_ndebug}")
elseif(STSBIO_SIMBODY_NDEBUG)
    set(_simbody_ndebug ON)
endif()
if(NOT _simbody_ndebug)
    # Remove NDEBUG whatever the build type added, and make sure it stays undefined.
    foreach(_v CMAKE_CXX_FLAGS_RELEASE CMAKE_CXX_FLAGS_RELWITHDEBINFO CMAKE_CXX_FLAGS_MINSIZEREL)
        string(REPLACE "-DNDEBUG" "" ${_v} "${${_v}}")
    endforeach()
    target_compile_options(_shim PRIVATE -UNDEBUG)
    target_compile_definitions(_shim PRIVATE STSBIO_SIMBODY_ASSERTS=1)
endif()

install(TARGETS _shim LIBRARY DESTINATION stsbio)
