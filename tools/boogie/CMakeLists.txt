add_executable(boogie main.cpp)
