# Every third-party dependency comes from a Debian package and is wrapped here in an
# imported target named softbench::<dep>. Nothing is downloaded at build time.
# Install them with scripts/install-deps.sh.
find_package(PkgConfig REQUIRED)

# Eigen 3.4 (header only).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Bullet 3.24, double precision build. BulletConfig*.cmake only sets variables, so the
# pkg-config file is used; it carries -DBT_USE_DOUBLE_PRECISION, which every TU that
# includes Bullet headers must see (else the ABI of btScalar silently mismatches).
pkg_check_modules(BULLET64 REQUIRED IMPORTED_TARGET bullet-float64)
add_library(softbench::bullet INTERFACE IMPORTED)
target_link_libraries(softbench::bullet INTERFACE PkgConfig::BULLET64)
target_compile_definitions(softbench::bullet INTERFACE BT_USE_DOUBLE_PRECISION)

# OSMesa (Mesa gallium, llvmpipe). Link -lOSMesa only: it exports the whole GL API.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(softbench::osmesa INTERFACE IMPORTED)
target_link_libraries(softbench::osmesa INTERFACE PkgConfig::OSMESA)

# PCL 1.13: only the components we use, common and io (PCD and PNG files); optional
# (SOFTBENCH_WITH_PCL). Keep PCL includes in very few .cpp files (~11 s and ~1 GB per heavy TU).
if(SOFTBENCH_WITH_PCL)
  find_package(PCL 1.13 QUIET COMPONENTS common io)
  if(NOT PCL_FOUND)
    message(FATAL_ERROR "PCL 1.13 (common, io) not found: install libpcl-dev (scripts/install-deps.sh), or "
                        "configure with -DSOFTBENCH_WITH_PCL=OFF to build without recordings and PCD export")
  endif()
  add_library(softbench::pcl INTERFACE IMPORTED)
  target_include_directories(softbench::pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
  target_link_libraries(softbench::pcl INTERFACE ${PCL_LIBRARIES})
else()
  message(STATUS "softbench: SOFTBENCH_WITH_PCL=OFF: no recordings (run --save-clouds, track), no PCD/PNG depth export")
endif()

# nanoflann (header only): the k-d tree for hot nearest-neighbour loops.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
add_library(softbench::nanoflann INTERFACE IMPORTED)
target_include_directories(softbench::nanoflann SYSTEM INTERFACE ${NANOFLANN_INCLUDE_DIR})

# SuiteSparse (CHOLMOD, KLU, UMFPACK) for the selectable sparse backends.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib cholmod klu umfpack amd colamd camd ccolamd btf suitesparseconfig)
  find_library(SUITESPARSE_${lib}_LIBRARY ${lib} REQUIRED)
  list(APPEND SUITESPARSE_LIBRARIES ${SUITESPARSE_${lib}_LIBRARY})
endforeach()
add_library(softbench::suitesparse INTERFACE IMPORTED)
target_include_directories(softbench::suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(softbench::suitesparse INTERFACE ${SUITESPARSE_LIBRARIES})

# yaml-cpp, CLI11, nlohmann_json, fmt, stb (stb_image_write is compiled into libstb).
find_package(yaml-cpp REQUIRED)
add_library(softbench::yaml INTERFACE IMPORTED)
target_link_libraries(softbench::yaml INTERFACE yaml-cpp)
find_package(CLI11 REQUIRED)
add_library(softbench::cli11 INTERFACE IMPORTED)
target_link_libraries(softbench::cli11 INTERFACE CLI11::CLI11)
find_package(nlohmann_json 3 REQUIRED)
add_library(softbench::json INTERFACE IMPORTED)
target_link_libraries(softbench::json INTERFACE nlohmann_json::nlohmann_json)
find_package(fmt REQUIRED)
add_library(softbench::fmt INTERFACE IMPORTED)
target_link_libraries(softbench::fmt INTERFACE fmt::fmt)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
add_library(softbench::stb INTERFACE IMPORTED)
target_link_libraries(softbench::stb INTERFACE PkgConfig::STB)

find_package(Threads REQUIRED)

if(SOFTBENCH_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(Catch)
endif()
