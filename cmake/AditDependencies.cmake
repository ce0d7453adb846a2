# Every third-party dependency of Adit, found the way PLATFORM.md records for Debian 12.
# deploy/bootstrap.sh installs the packages that provide them.

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)          # Eigen3::Eigen
find_package(fastcdr REQUIRED)                        # fastcdr
find_package(fastrtps REQUIRED)                       # fastrtps (Fast DDS 2.9)
find_package(octomap REQUIRED)                        # octomap, octomath
find_package(dynamicEDT3D REQUIRED)                   # dynamicedt3d (distance maps over OctoMap)
find_package(SQLite3 REQUIRED)                        # SQLite::SQLite3
find_package(nanoflann REQUIRED)                      # nanoflann::nanoflann (kd-tree)
find_package(liblzf REQUIRED)                         # liblzf::liblzf (PCD binary_compressed)
find_package(nlohmann_json 3 REQUIRED)                # nlohmann_json::nlohmann_json
find_package(CLI11 2 REQUIRED)                        # CLI11::CLI11 (command lines, header-only)
find_package(embree 3 REQUIRED)                       # embree (simulator ray casting)
find_package(tomlplusplus 3 REQUIRED)                 # tomlplusplus::tomlplusplus (server config)
find_package(spdlog 1.10 REQUIRED)                    # spdlog::spdlog (server log)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)    # OpenSSL::Crypto (webhook HMAC-SHA256)
# cpp-httplib (REST API, its client in `adit`): Debian ships it as a compiled library whose
# header must see the same feature macros it was built with (OpenSSL, zlib, brotli); its
# pkg-config file carries them, so it is only ever used through adit::httplib.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib>=0.11)
add_library(adit_httplib INTERFACE)
target_link_libraries(adit_httplib INTERFACE PkgConfig::CPP_HTTPLIB)
add_library(adit::httplib ALIAS adit_httplib)

# OMPL: Debian's ${OMPL_LIBRARIES} lists boost libraries no package provides, so build our
# own INTERFACE target from the library and include directories.
find_package(ompl REQUIRED)
find_library(ADIT_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIRS} NO_DEFAULT_PATH REQUIRED)
add_library(adit_ompl INTERFACE)
add_library(adit::ompl ALIAS adit_ompl)
target_include_directories(adit_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(adit_ompl INTERFACE ${ADIT_OMPL_LIBRARY} Eigen3::Eigen)

# OctoMap's exported targets carry no include directory on Debian; give them one.
add_library(adit_octomap INTERFACE)
add_library(adit::octomap ALIAS adit_octomap)
target_include_directories(adit_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(adit_octomap INTERFACE octomap octomath)

# PCL 1.13 (registration, outlier removal in adit::mapping only): the components used, headers
# as SYSTEM (-Werror stays clean), and not PCL_DEFINITIONS (build-machine compile flags). VTK
# is an optional dependency of pcl_2d that Debian's VTK config cannot load without MPI: skip it.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search filters registration)
add_library(adit_pcl INTERFACE)
add_library(adit::pcl ALIAS adit_pcl)
target_include_directories(adit_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(adit_pcl INTERFACE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES}
                                         ${PCL_SEARCH_LIBRARIES} ${PCL_FILTERS_LIBRARIES}
                                         ${PCL_REGISTRATION_LIBRARIES})

find_program(ADIT_FASTDDSGEN fastddsgen REQUIRED)

if(ADIT_BUILD_TESTS)
  find_package(GTest REQUIRED)                        # GTest::gtest_main, GTest::gmock
  find_package(benchmark REQUIRED)                    # benchmark::benchmark
  find_package(yaml-cpp 0.7 REQUIRED)                 # yaml-cpp (test of server/openapi.yaml)
  find_package(PNG REQUIRED)                          # PNG::PNG (the report's browser test)
  # Headless browser of the mission report's test (Debian chromium); the test fails naming it
  # when absent.
  find_program(ADIT_CHROMIUM chromium)
  if(NOT ADIT_CHROMIUM)
    set(ADIT_CHROMIUM /usr/bin/chromium)
  endif()
  include(GoogleTest)
endif()
