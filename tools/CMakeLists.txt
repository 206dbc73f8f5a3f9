add_subdirectory(analysis)
add_subdirectory(io)
add_subdirectory(train)
add_subdirectory(boogie)
