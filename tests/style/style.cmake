# The structure checks of deploy/lint/lint.sh (label `style`): formatting,
# function sizes, no reference to the old brief, README length. They read
# the source tree through git, so they run on a clone, not on a tarball.
add_test(NAME style.lint COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/lint/lint.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(style.lint PROPERTIES LABELS style TIMEOUT 300)
# The function-size check on files made for it (it must catch what it names).
add_test(NAME style.function_sizes COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/test_function_sizes.py)
set_tests_properties(style.function_sizes PROPERTIES LABELS style TIMEOUT 60)
