# Warning set applied to every sbnav target through sbnav_warnings().
add_library(sbnav_warnings INTERFACE)
target_compile_options(sbnav_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
# sbnav never reads errno after maths calls; this lets sqrt compile to one instruction.
target_compile_options(sbnav_warnings INTERFACE -fno-math-errno)
if(SBNAV_WERROR)
  target_compile_options(sbnav_warnings INTERFACE -Werror)
endif()
