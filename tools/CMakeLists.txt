add_subdirectory(analysis)
add_subdirectory(io)
add_subdirectory(boogie)
