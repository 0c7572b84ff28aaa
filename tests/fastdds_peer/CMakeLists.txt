# A secured Fast DDS peer (Debian's libfastrtps 2.9, built with OpenSSL) for
# tests/tests/security_fastdds.rs: another vendor's DDS Security implementation beside ours.
cmake_minimum_required(VERSION 3.16)
project(fastdds_peer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(fastrtps REQUIRED)
find_package(fastcdr REQUIRED)
add_executable(fastdds_peer peer.cpp)
target_link_libraries(fastdds_peer fastrtps fastcdr)
