add_subdirectory(ttctl)
