# CMake toolchain for the aarch64 determinism probe: Debian's cross compiler and the arm64
# multiarch libraries (libsleef-dev:arm64, libtomlplusplus-dev:arm64), run under qemu-aarch64.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# Debian multiarch: find_* look in /usr/lib/aarch64-linux-gnu and /usr/include/aarch64-linux-gnu;
# architecture-independent headers (Eigen, CLI11, nlohmann-json) come from /usr/share and /usr/include.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64)
