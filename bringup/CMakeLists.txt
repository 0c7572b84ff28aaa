cmake_minimum_required(VERSION 3.8)
project(balance_bringup NONE)
find_package(ament_cmake REQUIRED)
# The repository's config/ and urdf/ (one copy, shared with launch_scripts/) and the ROS
# launch files, to share/balance_bringup.
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/../config ${CMAKE_CURRENT_SOURCE_DIR}/../urdf
        DESTINATION share/${PROJECT_NAME})
install(DIRECTORY launch DESTINATION share/${PROJECT_NAME})
ament_package()
