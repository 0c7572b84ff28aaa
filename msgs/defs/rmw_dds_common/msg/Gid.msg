# A GID of a DDS entity (16 bytes since ROS 2 Iron; 24 in Humble).
char[16] data
