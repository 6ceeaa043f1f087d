add_subdirectory(mcap)
add_subdirectory(schema)
add_subdirectory(dds)
add_subdirectory(component)
