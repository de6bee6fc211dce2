add_subdirectory(core)
add_subdirectory(experiment)
add_subdirectory(cli)
