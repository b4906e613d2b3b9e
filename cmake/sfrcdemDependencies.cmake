# Finds the three dependencies of the library target. Each is a Debian package; when one is
# missing, configuration stops and names the package to install.
macro(sfrcdem_require package debian_package)
  find_package(${package} ${ARGN} QUIET CONFIG)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR "sfrcdem needs ${package}: install the Debian package '${debian_package}' "
                        "(apt-get install ${debian_package}), or run scripts/install-deps.sh")
  endif()
endmacro()

sfrcdem_require(Eigen3 libeigen3-dev)
sfrcdem_require(xsimd libxsimd-dev)
sfrcdem_require(nlohmann_json nlohmann-json3-dev)
# xxHash is used header-only (XXH_INLINE_ALL, io/sealed_file.hpp): only its header is needed.
find_path(SFRCDEM_XXHASH_INCLUDE_DIR xxhash.h)
if(NOT SFRCDEM_XXHASH_INCLUDE_DIR)
  message(FATAL_ERROR "sfrcdem needs xxHash's header: install the Debian package 'libxxhash-dev' "
                      "(apt-get install libxxhash-dev), or run scripts/install-deps.sh")
endif()

# Debian's xsimd 8.1 exports a target that links 'xtl', a library Debian does not ship;
# xsimd itself is header-only, so the link item is dropped.
if(TARGET xsimd)
  set_target_properties(xsimd PROPERTIES INTERFACE_LINK_LIBRARIES "")
endif()
