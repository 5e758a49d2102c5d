add_subdirectory(launch)
add_subdirectory(forge)
add_subdirectory(tools)
