add_subdirectory(core)
add_subdirectory(experiment)
add_subdirectory(server)
add_subdirectory(cli)
