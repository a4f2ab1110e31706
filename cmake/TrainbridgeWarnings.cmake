# Warnings of trainbridge's own targets.  Third-party headers (Eigen, SuiteSparse, Spectra,
# pybind11, GoogleTest, Google Benchmark) come in through their imported targets as SYSTEM
# include directories, so these flags, and -Werror, judge our code only.
#
# TRAINBRIDGE_WERROR (the developer build: the Makefile's editable install and `make test` turn
# it on) makes every warning an error.  A wheel built by pip leaves it off: a newer compiler's new
# warnings must not break a user's install.
option(TRAINBRIDGE_WERROR "Treat warnings in trainbridge's own code as errors (developer build)" OFF)

function(trainbridge_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${TRAINBRIDGE_WERROR}>:-Werror>)
endfunction()
