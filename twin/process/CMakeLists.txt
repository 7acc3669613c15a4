# A call in a forked child process under time and memory limits (POSIX: fork, poll, rlimit): the
# CAD import runs OpenCASCADE there, so a corrupt file cannot take the program down.
add_library(props_process STATIC isolated_call.cpp)
add_library(props::process ALIAS props_process)
target_link_libraries(props_process PUBLIC props::core PRIVATE props_warnings)
